/* mesh_io.c - Gmsh 2.2 ASCII mesh files (write and read back) and VTK XML .vtu output. */
#include "mesh/mesh.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/consts.h"
#include "core/fileio.h"

/*
 * Gmsh 2.2 (what gmsh 4.8 still reads and GetDP expects): nodes numbered from
 * 1; each element carries two tags, physical and elementary, here equal:
 * triangles (type 2) region index + 1, boundary lines (type 1) 100 + boundary
 * tag. $PhysicalNames names both, so GetDP groups can say Region[ gap ].
 * Coordinates with %.17g so a round trip is exact.
 */

#define MSH_LINE_TAG0 100

/* ---- writer ------------------------------------------------------------ */

static int tag_present(const vc_mesh *m, int tag)
{
    for (int e = 0; e < m->n_edges; e++) {
        if (m->edge_tag[e] == tag)
            return 1;
    }
    return 0;
}

static vc_status check_mesh(const vc_mesh *m, const char *path, vc_error *err)
{
    if (!m || m->n_nodes < 0 || m->n_tri < 0 || m->n_edges < 0 || m->n_regions < 0 ||
        (m->n_nodes && !m->xy) || (m->n_tri && (!m->tri || !m->tri_region)) ||
        (m->n_edges && (!m->edge || !m->edge_tag)))
        return vc_error_set(err, VC_ERR_INPUT, path, 0, "mesh: incomplete mesh");
    for (int t = 0; t < 3 * m->n_tri; t++) {
        if (m->tri[t] < 0 || m->tri[t] >= m->n_nodes)
            return vc_error_set(err, VC_ERR_INPUT, path, 0, "mesh: triangle %d has node %d",
                                t / 3, m->tri[t]);
    }
    for (int t = 0; t < m->n_tri; t++) {
        if (m->tri_region[t] < 0 || m->tri_region[t] >= m->n_regions)
            return vc_error_set(err, VC_ERR_INPUT, path, 0, "mesh: triangle %d has region %d",
                                t, m->tri_region[t]);
    }
    for (int e = 0; e < 2 * m->n_edges; e++) {
        if (m->edge[e] < 0 || m->edge[e] >= m->n_nodes)
            return vc_error_set(err, VC_ERR_INPUT, path, 0, "mesh: edge %d has node %d", e / 2,
                                m->edge[e]);
    }
    return VC_OK;
}

vc_status vc_mesh_write_msh(const vc_mesh *m, const char *path, vc_error *err)
{
    vc_status st = check_mesh(m, path, err);
    if (st != VC_OK)
        return st;
    vc_afile f;
    st = vc_afile_open(&f, path, NULL, 0, err);
    if (st != VC_OK)
        return st;
    FILE *fp = f.fp;
    fprintf(fp, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n");
    int nbt = 0;
    for (int t = VC_BND_SYM_X; t <= VC_BND_FAR; t++)
        nbt += tag_present(m, t);
    fprintf(fp, "$PhysicalNames\n%d\n", m->n_regions + nbt);
    for (int t = VC_BND_SYM_X; t <= VC_BND_FAR; t++) {
        if (tag_present(m, t))
            fprintf(fp, "1 %d \"%s\"\n", MSH_LINE_TAG0 + t, vc_boundary_tag_str((vc_boundary_tag)t));
    }
    for (int r = 0; r < m->n_regions; r++)
        fprintf(fp, "2 %d \"%.*s\"\n", r + 1, (int)sizeof m->region[r].name, m->region[r].name);
    fprintf(fp, "$EndPhysicalNames\n$Nodes\n%d\n", m->n_nodes);
    for (int i = 0; i < m->n_nodes; i++)
        fprintf(fp, "%d %.17g %.17g 0\n", i + 1, m->xy[2 * i], m->xy[2 * i + 1]);
    fprintf(fp, "$EndNodes\n$Elements\n%d\n", m->n_edges + m->n_tri);
    int id = 1;
    for (int e = 0; e < m->n_edges; e++, id++) {
        int tag = MSH_LINE_TAG0 + m->edge_tag[e];
        fprintf(fp, "%d 1 2 %d %d %d %d\n", id, tag, tag, m->edge[2 * e] + 1,
                m->edge[2 * e + 1] + 1);
    }
    for (int t = 0; t < m->n_tri; t++, id++) {
        int tag = m->tri_region[t] + 1;
        fprintf(fp, "%d 2 2 %d %d %d %d %d\n", id, tag, tag, m->tri[3 * t] + 1,
                m->tri[3 * t + 1] + 1, m->tri[3 * t + 2] + 1);
    }
    fprintf(fp, "$EndElements\n");
    return vc_afile_commit(&f, err);
}

/* ---- reader ------------------------------------------------------------ */

/* A cursor over the file text that counts lines for error messages. */
typedef struct {
    const char *p;
    int line;
    const char *path;
    vc_error *err;
} cursor;

static void skip_space(cursor *c)
{
    while (*c->p == ' ' || *c->p == '\t' || *c->p == '\r' || *c->p == '\n') {
        if (*c->p == '\n')
            c->line++;
        c->p++;
    }
}

/* Next whitespace-delimited word into buf; 0 at end of text. */
static int next_word(cursor *c, char *buf, size_t size)
{
    skip_space(c);
    size_t n = 0;
    while (*c->p && *c->p != ' ' && *c->p != '\t' && *c->p != '\r' && *c->p != '\n') {
        if (n + 1 < size)
            buf[n++] = *c->p;
        c->p++;
    }
    buf[n] = '\0';
    return n > 0;
}

static vc_status read_long(cursor *c, long lo, long hi, long *out, const char *what)
{
    char w[64];
    if (!next_word(c, w, sizeof w))
        return vc_error_set(c->err, VC_ERR_INPUT, c->path, c->line,
                            "unexpected end of file (expected %s)", what);
    char *end;
    errno = 0;
    long v = strtol(w, &end, 10);
    if (*end || errno || v < lo || v > hi)
        return vc_error_set(c->err, VC_ERR_INPUT, c->path, c->line,
                            "bad %s '%s' (expected an integer in %ld..%ld)", what, w, lo, hi);
    *out = v;
    return VC_OK;
}

static vc_status read_double(cursor *c, double *out, const char *what)
{
    char w[64];
    if (!next_word(c, w, sizeof w))
        return vc_error_set(c->err, VC_ERR_INPUT, c->path, c->line,
                            "unexpected end of file (expected %s)", what);
    char *end;
    double v = strtod(w, &end);
    if (*end || !isfinite(v))
        return vc_error_set(c->err, VC_ERR_INPUT, c->path, c->line,
                            "bad %s '%s' (expected a finite number)", what, w);
    *out = v;
    return VC_OK;
}

static void skip_line(cursor *c)
{
    while (*c->p && *c->p != '\n')
        c->p++;
}

/* Skip to the line holding `word` (e.g. "$EndNodes"). */
static vc_status expect_word(cursor *c, const char *word)
{
    char w[64];
    if (!next_word(c, w, sizeof w) || strcmp(w, word) != 0)
        return vc_error_set(c->err, VC_ERR_INPUT, c->path, c->line, "expected %s, found '%s'",
                            word, w);
    return VC_OK;
}

static void infer_kind(vc_region *r)
{
    if (strncmp(r->name, "magnet", 6) == 0)
        r->kind = VC_REGION_MAGNET;
    else if (strncmp(r->name, "iron", 4) == 0)
        r->kind = VC_REGION_IRON;
    else if (strncmp(r->name, "coil", 4) == 0)
        r->kind = VC_REGION_COIL;
    else
        r->kind = VC_REGION_AIR;
}

typedef struct {
    long *node_id;       /* file id per node, in file order */
    int n_nodes;
    double *xy;
    int *tri, *tri_tag;
    int n_tri, cap_tri;
    int *edge, *edge_tag;
    int n_edges, cap_edges;
    char (*pname)[32];   /* physical names of dim 2 by tag (index tag - 1) */
    int n_pname;
} msh_data;

static void msh_data_free(msh_data *d)
{
    free(d->node_id);
    free(d->xy);
    free(d->tri);
    free(d->tri_tag);
    free(d->edge);
    free(d->edge_tag);
    free(d->pname);
    memset(d, 0, sizeof *d);
}

/* Room for one more triangle / line; the arrays double (capacity capped). */
static int next_cap(int cap, int need)
{
    int nc = cap ? cap : 1024;
    while (nc < need) {
        if (nc > INT_MAX / 4)
            return -1;
        nc *= 2;
    }
    return nc;
}

static int room_tri(msh_data *d)
{
    if (d->n_tri < d->cap_tri)
        return 1;
    int nc = next_cap(d->cap_tri, d->n_tri + 1);
    if (nc < 0)
        return 0;
    int *a = realloc(d->tri, sizeof(int) * 3 * (size_t)nc);
    if (!a)
        return 0;
    d->tri = a;
    int *b = realloc(d->tri_tag, sizeof(int) * (size_t)nc);
    if (!b)
        return 0;
    d->tri_tag = b;
    d->cap_tri = nc;
    return 1;
}

static int room_edge(msh_data *d)
{
    if (d->n_edges < d->cap_edges)
        return 1;
    int nc = next_cap(d->cap_edges, d->n_edges + 1);
    if (nc < 0)
        return 0;
    int *a = realloc(d->edge, sizeof(int) * 2 * (size_t)nc);
    if (!a)
        return 0;
    d->edge = a;
    int *b = realloc(d->edge_tag, sizeof(int) * (size_t)nc);
    if (!b)
        return 0;
    d->edge_tag = b;
    d->cap_edges = nc;
    return 1;
}

static vc_status parse_names(cursor *c, msh_data *d)
{
    long n;
    vc_status st = read_long(c, 0, 1000000, &n, "number of physical names");
    for (long k = 0; st == VC_OK && k < n; k++) {
        long dim, tag;
        if ((st = read_long(c, 0, 3, &dim, "dimension")) != VC_OK ||
            (st = read_long(c, 1, INT_MAX, &tag, "physical tag")) != VC_OK)
            break;
        skip_space(c);
        const char *q = c->p;
        if (*q != '"')
            return vc_error_set(c->err, VC_ERR_INPUT, c->path, c->line,
                                "expected a quoted physical name");
        q++;
        const char *e = q;
        while (*e && *e != '"' && *e != '\n')
            e++;
        if (*e != '"')
            return vc_error_set(c->err, VC_ERR_INPUT, c->path, c->line,
                                "unterminated physical name");
        if (dim == 2 && tag <= 100000) {
            if (tag > d->n_pname) {
                void *g = realloc(d->pname, sizeof *d->pname * (size_t)tag);
                if (!g)
                    return vc_error_set(c->err, VC_ERR_NOMEM, c->path, 0, "out of memory");
                d->pname = g;
                memset(d->pname + d->n_pname, 0, sizeof *d->pname * (size_t)(tag - d->n_pname));
                d->n_pname = (int)tag;
            }
            size_t len = (size_t)(e - q);
            if (len >= sizeof d->pname[0])
                len = sizeof d->pname[0] - 1;
            memcpy(d->pname[tag - 1], q, len);
            d->pname[tag - 1][len] = '\0';
        }
        c->p = e + 1;
    }
    if (st != VC_OK)
        return st;
    return expect_word(c, "$EndPhysicalNames");
}

static vc_status parse_nodes(cursor *c, msh_data *d)
{
    long n;
    vc_status st = read_long(c, 0, INT_MAX / 2, &n, "number of nodes");
    if (st != VC_OK)
        return st;
    d->n_nodes = (int)n;
    d->node_id = malloc(sizeof(long) * ((size_t)n + 1));
    d->xy = malloc(sizeof(double) * (2 * (size_t)n + 1));
    if (!d->node_id || !d->xy)
        return vc_error_set(c->err, VC_ERR_NOMEM, c->path, 0, "out of memory");
    for (long i = 0; i < n; i++) {
        double z;
        if ((st = read_long(c, 1, INT_MAX, &d->node_id[i], "node id")) != VC_OK ||
            (st = read_double(c, &d->xy[2 * i], "x")) != VC_OK ||
            (st = read_double(c, &d->xy[2 * i + 1], "y")) != VC_OK ||
            (st = read_double(c, &z, "z")) != VC_OK)
            return st;
    }
    return expect_word(c, "$EndNodes");
}

static vc_status parse_elements(cursor *c, msh_data *d)
{
    long n;
    vc_status st = read_long(c, 0, INT_MAX / 2, &n, "number of elements");
    for (long k = 0; st == VC_OK && k < n; k++) {
        long id, type, ntag, tag0 = 0, v;
        if ((st = read_long(c, 1, LONG_MAX, &id, "element id")) != VC_OK ||
            (st = read_long(c, 1, 1000, &type, "element type")) != VC_OK ||
            (st = read_long(c, 0, 100, &ntag, "number of tags")) != VC_OK)
            break;
        for (long j = 0; j < ntag && st == VC_OK; j++) {
            st = read_long(c, LONG_MIN, LONG_MAX, &v, "element tag");
            if (j == 0)
                tag0 = v;
        }
        if (st != VC_OK)
            break;
        if (type != 1 && type != 2) { /* points and other elements: not ours */
            skip_line(c);
            continue;
        }
        if (ntag < 1)
            return vc_error_set(c->err, VC_ERR_INPUT, c->path, c->line,
                                "element %ld has no physical tag", id);
        long nv[3];
        int nn = type == 1 ? 2 : 3;
        for (int j = 0; j < nn && st == VC_OK; j++)
            st = read_long(c, 1, LONG_MAX, &nv[j], "element node");
        if (st != VC_OK)
            break;
        if (type == 2) {
            if (tag0 < 1 || tag0 > 100000)
                return vc_error_set(c->err, VC_ERR_INPUT, c->path, c->line,
                                    "triangle %ld: physical tag %ld is not a region (1..100000)",
                                    id, tag0);
            if (!room_tri(d))
                return vc_error_set(c->err, VC_ERR_NOMEM, c->path, 0, "out of memory");
            for (int j = 0; j < 3; j++)
                d->tri[3 * d->n_tri + j] = nv[j] > INT_MAX ? -1 : (int)nv[j];
            d->tri_tag[d->n_tri++] = (int)tag0;
        } else {
            long bt = tag0 - MSH_LINE_TAG0;
            if (bt < VC_BND_SYM_X || bt > VC_BND_FAR)
                continue; /* a line that is not one of our boundaries */
            if (!room_edge(d))
                return vc_error_set(c->err, VC_ERR_NOMEM, c->path, 0, "out of memory");
            for (int j = 0; j < 2; j++)
                d->edge[2 * d->n_edges + j] = nv[j] > INT_MAX ? -1 : (int)nv[j];
            d->edge_tag[d->n_edges++] = (int)bt;
        }
    }
    if (st != VC_OK)
        return st;
    return expect_word(c, "$EndElements");
}

/* File node ids -> 0-based indices through a table (ids must be unique). */
static vc_status renumber(cursor *c, msh_data *d)
{
    long max_id = 0;
    for (int i = 0; i < d->n_nodes; i++)
        max_id = d->node_id[i] > max_id ? d->node_id[i] : max_id;
    if (max_id > 16L * d->n_nodes + 1024)
        return vc_error_set(c->err, VC_ERR_INPUT, c->path, 0,
                            "node ids up to %ld for %d nodes: too sparse", max_id, d->n_nodes);
    int *map = malloc(sizeof(int) * ((size_t)max_id + 1));
    if (!map)
        return vc_error_set(c->err, VC_ERR_NOMEM, c->path, 0, "out of memory");
    for (long i = 0; i <= max_id; i++)
        map[i] = -1;
    vc_status st = VC_OK;
    for (int i = 0; i < d->n_nodes && st == VC_OK; i++) {
        if (map[d->node_id[i]] >= 0)
            st = vc_error_set(c->err, VC_ERR_INPUT, c->path, 0, "node id %ld appears twice",
                              d->node_id[i]);
        map[d->node_id[i]] = i;
    }
    for (int k = 0; k < 3 * d->n_tri && st == VC_OK; k++) {
        int v = d->tri[k];
        if (v < 1 || v > max_id || map[v] < 0)
            st = vc_error_set(c->err, VC_ERR_INPUT, c->path, 0,
                              "triangle %d uses node %d, which is not in $Nodes", k / 3, v);
        else
            d->tri[k] = map[v];
    }
    for (int k = 0; k < 2 * d->n_edges && st == VC_OK; k++) {
        int v = d->edge[k];
        if (v < 1 || v > max_id || map[v] < 0)
            st = vc_error_set(c->err, VC_ERR_INPUT, c->path, 0,
                              "line %d uses node %d, which is not in $Nodes", k / 2, v);
        else
            d->edge[k] = map[v];
    }
    free(map);
    return st;
}

static vc_status to_mesh(cursor *c, msh_data *d, vc_mesh **out)
{
    int nr = 0;
    for (int t = 0; t < d->n_tri; t++)
        nr = d->tri_tag[t] > nr ? d->tri_tag[t] : nr;
    vc_mesh *m = calloc(1, sizeof *m);
    if (!m)
        return vc_error_set(c->err, VC_ERR_NOMEM, c->path, 0, "out of memory");
    m->region = calloc((size_t)nr + 1, sizeof(vc_region));
    m->tri_region = malloc(sizeof(int) * ((size_t)d->n_tri + 1));
    if (!m->region || !m->tri_region) {
        vc_mesh_free(&m);
        return vc_error_set(c->err, VC_ERR_NOMEM, c->path, 0, "out of memory");
    }
    m->n_regions = nr;
    for (int r = 0; r < nr; r++) {
        vc_region *g = &m->region[r];
        if (r < d->n_pname && d->pname[r][0])
            snprintf(g->name, sizeof g->name, "%s", d->pname[r]);
        else
            snprintf(g->name, sizeof g->name, "region_%d", r);
        infer_kind(g);
    }
    const double pi = VC_PI;
    double amin = 180.0;
    for (int t = 0; t < d->n_tri; t++) {
        int *v = d->tri + 3 * t;
        const double *a = d->xy + 2 * v[0], *b = d->xy + 2 * v[1], *q = d->xy + 2 * v[2];
        double area2 = (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]);
        if (!(area2 != 0.0)) {
            vc_mesh_free(&m);
            return vc_error_set(c->err, VC_ERR_INPUT, c->path, 0, "triangle %d has zero area",
                                t);
        }
        if (area2 < 0) { /* make it counter-clockwise */
            int s = v[1];
            v[1] = v[2];
            v[2] = s;
        }
        for (int k = 0; k < 3; k++) {
            const double *u = d->xy + 2 * v[k], *w1 = d->xy + 2 * v[(k + 1) % 3],
                         *w2 = d->xy + 2 * v[(k + 2) % 3];
            double ex = w1[0] - u[0], ey = w1[1] - u[1], fx = w2[0] - u[0], fy = w2[1] - u[1];
            double ang = atan2(fabs(ex * fy - ey * fx), ex * fx + ey * fy) * 180.0 / pi;
            amin = ang < amin ? ang : amin;
        }
        m->tri_region[t] = d->tri_tag[t] - 1;
    }
    m->n_nodes = d->n_nodes;
    m->xy = d->xy;
    d->xy = NULL;
    m->n_tri = d->n_tri;
    m->tri = d->tri ? d->tri : malloc(sizeof(int));
    d->tri = NULL;
    m->n_edges = d->n_edges;
    m->edge = d->edge ? d->edge : malloc(sizeof(int));
    m->edge_tag = d->edge_tag ? d->edge_tag : malloc(sizeof(int));
    d->edge = d->edge_tag = NULL;
    m->min_angle_deg = d->n_tri ? amin : 0.0;
    if (!m->tri || !m->edge || !m->edge_tag) {
        vc_mesh_free(&m);
        return vc_error_set(c->err, VC_ERR_NOMEM, c->path, 0, "out of memory");
    }
    *out = m;
    return VC_OK;
}

vc_status vc_mesh_read_msh(const char *path, vc_mesh **out, vc_error *err)
{
    *out = NULL;
    char *text = NULL;
    size_t len = 0;
    vc_status st = vc_file_read_all(path, &text, &len, err);
    if (st != VC_OK)
        return st;
    cursor c = {text, 1, path, err};
    msh_data d;
    memset(&d, 0, sizeof d);
    int have_nodes = 0, have_elems = 0, have_format = 0;
    char w[64];
    /* sections in any order; each section is read once, unknown ones skipped */
    for (int guard = 0; st == VC_OK && guard < 1000 && next_word(&c, w, sizeof w); guard++) {
        if (strcmp(w, "$MeshFormat") == 0) {
            double ver;
            long ft, ds;
            if ((st = read_double(&c, &ver, "format version")) != VC_OK ||
                (st = read_long(&c, 0, 1, &ft, "file type")) != VC_OK ||
                (st = read_long(&c, 1, 16, &ds, "data size")) != VC_OK)
                break;
            if (ver < 2.0 || ver >= 3.0 || ft != 0) {
                st = vc_error_set(err, VC_ERR_INPUT, path, c.line,
                                  "unsupported mesh format %g (file type %ld): need ASCII 2.x",
                                  ver, ft);
                break;
            }
            have_format = 1;
            st = expect_word(&c, "$EndMeshFormat");
        } else if (strcmp(w, "$PhysicalNames") == 0) {
            st = parse_names(&c, &d);
        } else if (strcmp(w, "$Nodes") == 0 && !have_nodes) {
            have_nodes = 1;
            st = parse_nodes(&c, &d);
        } else if (strcmp(w, "$Elements") == 0 && !have_elems) {
            have_elems = 1;
            st = parse_elements(&c, &d);
        } else if (w[0] == '$' && strncmp(w, "$End", 4) != 0) {
            /* skip an unknown section up to its $End line */
            char endw[70];
            snprintf(endw, sizeof endw, "$End%s", w + 1);
            int found = 0;
            while (!found && next_word(&c, w, sizeof w))
                found = strcmp(w, endw) == 0;
            if (!found)
                st = vc_error_set(err, VC_ERR_INPUT, path, c.line, "missing %s", endw);
        } else {
            st = vc_error_set(err, VC_ERR_INPUT, path, c.line,
                              "unexpected '%s' outside a section", w);
        }
    }
    if (st == VC_OK && (!have_format || !have_nodes || !have_elems))
        st = vc_error_set(err, VC_ERR_INPUT, path, 0,
                          "not a Gmsh 2.2 mesh: missing $MeshFormat, $Nodes or $Elements");
    if (st == VC_OK)
        st = renumber(&c, &d);
    if (st == VC_OK)
        st = to_mesh(&c, &d, out);
    msh_data_free(&d);
    free(text);
    return st;
}

/* ---- VTK XML ----------------------------------------------------------- */

/* Attribute-safe copy of a field name. */
static void xml_name(char *dst, size_t size, const char *src)
{
    size_t n = 0;
    for (; *src && n + 7 < size; src++) {
        const char *rep = NULL;
        switch (*src) {
        case '&': rep = "&amp;"; break;
        case '<': rep = "&lt;"; break;
        case '>': rep = "&gt;"; break;
        case '"': rep = "&quot;"; break;
        default: break;
        }
        if (rep) {
            size_t l = strlen(rep);
            memcpy(dst + n, rep, l);
            n += l;
        } else {
            dst[n++] = *src;
        }
    }
    dst[n] = '\0';
}

vc_status vc_mesh_write_vtu(const vc_mesh *m, const char *path, const char *node_field_name,
                            const double *node_field, const char *cell_field_name,
                            const double *cell_field, vc_error *err)
{
    vc_status st = check_mesh(m, path, err);
    if (st != VC_OK)
        return st;
    vc_afile f;
    st = vc_afile_open(&f, path, NULL, 0, err);
    if (st != VC_OK)
        return st;
    FILE *fp = f.fp;
    char name[256];
    fprintf(fp, "<?xml version=\"1.0\"?>\n"
                "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                "<UnstructuredGrid>\n<Piece NumberOfPoints=\"%d\" NumberOfCells=\"%d\">\n",
            m->n_nodes, m->n_tri);
    if (node_field) {
        xml_name(name, sizeof name, node_field_name ? node_field_name : "node_field");
        fprintf(fp, "<PointData Scalars=\"%s\">\n<DataArray type=\"Float64\" Name=\"%s\" "
                    "format=\"ascii\">\n", name, name);
        for (int i = 0; i < m->n_nodes; i++)
            fprintf(fp, "%.17g\n", node_field[i]);
        fprintf(fp, "</DataArray>\n</PointData>\n");
    }
    fprintf(fp, "<CellData Scalars=\"region\">\n"
                "<DataArray type=\"Int32\" Name=\"region\" format=\"ascii\">\n");
    for (int t = 0; t < m->n_tri; t++)
        fprintf(fp, "%d\n", m->tri_region[t]);
    fprintf(fp, "</DataArray>\n");
    if (cell_field) {
        xml_name(name, sizeof name, cell_field_name ? cell_field_name : "cell_field");
        fprintf(fp, "<DataArray type=\"Float64\" Name=\"%s\" format=\"ascii\">\n", name);
        for (int t = 0; t < m->n_tri; t++)
            fprintf(fp, "%.17g\n", cell_field[t]);
        fprintf(fp, "</DataArray>\n");
    }
    fprintf(fp, "</CellData>\n<Points>\n"
                "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (int i = 0; i < m->n_nodes; i++)
        fprintf(fp, "%.17g %.17g 0\n", m->xy[2 * i], m->xy[2 * i + 1]);
    fprintf(fp, "</DataArray>\n</Points>\n<Cells>\n"
                "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n");
    for (int t = 0; t < m->n_tri; t++)
        fprintf(fp, "%d %d %d\n", m->tri[3 * t], m->tri[3 * t + 1], m->tri[3 * t + 2]);
    fprintf(fp, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for (int t = 0; t < m->n_tri; t++)
        fprintf(fp, "%lld\n", 3LL * (t + 1));
    fprintf(fp, "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for (int t = 0; t < m->n_tri; t++)
        fprintf(fp, "5\n"); /* VTK_TRIANGLE */
    fprintf(fp, "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    return vc_afile_commit(&f, err);
}

/* test_design.c - design files: defaults, units, origins, --set, every kind of
 * rejection with its line, and the effective design re-loading to itself. */
#include <dirent.h>
#include <limits.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>

#include "core/design.h"
#include "control/control.h"
#include "core/fileio.h"
#include "mesh/mesh.h"
#include "optim/optim.h"
#include "testutil.h"

static void test_grand_key(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    vc_status s = vc_design_load("data/designs/grand_key.ini", NULL, 0, &df, &err);
    if (s != VC_OK)
        fail_msg("%s:%d: %s", err.file, err.line, err.msg);
    const vc_design *d = &df->d;
    assert_true(vc_test_reldiff(d->key.width_m, 0.014) < 1e-15);
    assert_true(vc_test_reldiff(d->coil.height_m, 0.0198) < 1e-15);
    assert_true(vc_test_reldiff(d->coil.j_design_A_per_m2, 5e6) < 1e-15);
    assert_true(vc_test_reldiff(d->coil.temperature_K, 293.15) < 1e-15);
    assert_int_equal(d->coil.turns, 218);
    assert_true(d->magnet.thickness_m == 0.0); /* auto */
    assert_true(vc_test_reldiff(d->sensors.sample_rate_Hz, 23000) < 1e-15);
    assert_string_equal(d->iron.material, "1010");
    int i = vc_design_find("key", "width");
    assert_int_equal(df->origin[i], VC_ORIGIN_FILE);
    assert_int_equal(df->line[i], 7);
    i = vc_design_find("fem", "h_gap");
    assert_int_equal(df->origin[i], VC_ORIGIN_DEFAULT);
    vc_design_free(&df);
    assert_null(df);
}

static void test_set_overrides(void **state)
{
    (void)state;
    const char *sets[] = {"key.width=12 mm", " coil.turns = 150", "fem.symmetry=half",
                          "coil.temperature=60 degC"};
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", sets, 4, &df, &err), VC_OK);
    assert_true(vc_test_reldiff(df->d.key.width_m, 0.012) < 1e-15);
    assert_int_equal(df->d.coil.turns, 150);
    assert_int_equal(df->d.fem.symmetry, 1);
    assert_true(vc_test_reldiff(df->d.coil.temperature_K, 333.15) < 1e-15);
    int i = vc_design_find("coil", "turns");
    assert_int_equal(df->origin[i], VC_ORIGIN_SET);
    assert_int_equal(df->line[i], 2);
    vc_design_free(&df);

    const char *bad[][2] = {
        {"key.width=14 A", "is a current"},
        {"coil.nope=3", "unknown key"},
        {"width=3", "section.key=value"},
        {"coil.fill_factor=2", "out of range"},
    };
    for (int k = 0; k < 4; k++) {
        vc_error_clear(&err);
        vc_status s = vc_design_load("data/designs/grand_key.ini", bad[k], 1, &df, &err);
        assert_true(s != VC_OK);
        assert_null(df);
        if (!strstr(err.msg, bad[k][1]))
            fail_msg("--set %s: '%s' lacks '%s'", bad[k][0], err.msg, bad[k][1]);
        assert_string_equal(err.file, "--set");
        assert_int_equal(err.line, 1);
    }
}

/* tests/data/bad/design_*.L<line>.ini: VC_ERR_INPUT at that line. */
static void test_bad_corpus(void **state)
{
    (void)state;
    DIR *dir = opendir("tests/data/bad");
    assert_non_null(dir);
    struct dirent *e;
    int n = 0;
    while ((e = readdir(dir))) {
        if (strncmp(e->d_name, "design_", 7) != 0)
            continue;
        int want = atoi(strstr(e->d_name, ".L") + 2);
        char path[512];
        snprintf(path, sizeof path, "tests/data/bad/%s", e->d_name);
        vc_design_file *df = NULL;
        vc_error err;
        vc_error_clear(&err);
        vc_status s = vc_design_load(path, NULL, 0, &df, &err);
        if (s != VC_ERR_INPUT)
            fail_msg("%s: status %d", path, s);
        if (err.line != want)
            fail_msg("%s: line %d, expected %d (%s)", path, err.line, want, err.msg);
        assert_string_equal(err.file, path);
        assert_null(df);
        n++;
    }
    closedir(dir);
    assert_true(n >= 10);
}

/* Issue 27: a line is read whatever its length, never refused and never split: a
 * 1,000-character comment whose end looks like a key stays a comment, and a material
 * path of over 300 characters (written on a line of its own) is the table read. */
static void test_long_lines(void **state)
{
    (void)state;
    char dir[PATH_MAX] = "/tmp/vc_longXXXXXX";
    assert_non_null(mkdtemp(dir));
    char deep[PATH_MAX];
    snprintf(deep, sizeof deep, "%s", dir);
    for (int k = 0; k < 4; k++) { /* four folders of 70 characters */
        size_t n = strlen(deep);
        deep[n++] = '/';
        memset(deep + n, 'a' + k, 70);
        deep[n + 70] = '\0';
        assert_int_equal(mkdir(deep, 0755), 0);
    }
    char table[PATH_MAX + 32], cmd[2 * PATH_MAX + 96];
    snprintf(table, sizeof table, "%s/steel.csv", deep);
    assert_true(strlen(table) > 300);
    snprintf(cmd, sizeof cmd, "cp data/materials/1010.csv '%s'", table);
    assert_int_equal(vc_test_run(cmd, NULL, NULL), 0);
    FILE *fp = fopen("data/designs/grand_key.ini", "r");
    assert_non_null(fp);
    static char text[1 << 16], xs[1000], comment[1100];
    size_t n = fread(text, 1, sizeof text - 1, fp);
    fclose(fp);
    text[n] = '\0';
    memset(xs, 'x', sizeof xs - 1);
    snprintf(comment, sizeof comment, "; %s turns = 5", xs);
    char *mat = strstr(text, "\nmaterial = 1010");
    assert_non_null(mat);
    char *eol = strchr(mat + 1, '\n');
    static char edited[1 << 17];
    snprintf(edited, sizeof edited, "%.*s\n%s\nmaterial = %s ; a deep path\n%s", (int)(mat - text), text,
             comment, table, eol + 1);
    assert_true(strlen(comment) > 999);
    char *path = vc_test_tmpfile(edited, ".ini");
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    if (vc_design_load(path, NULL, 0, &df, &err) != VC_OK)
        fail_msg("%s:%d: %s", err.file, err.line, err.msg);
    assert_string_equal(df->d.iron.material, table);
    assert_string_equal(df->d.files.iron, table);
    vc_design_file *ref = NULL;
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", NULL, 0, &ref, &err), VC_OK);
    assert_int_equal(df->d.coil.turns, ref->d.coil.turns); /* the comment's tail is no key */
    vc_design_free(&df);
    vc_design_free(&ref);
    unlink(path);
    free(path);
    vc_test_rmtree(dir);
}

/* The effective design written as INI loads back to identical values. */
static void test_to_ini_round_trip(void **state)
{
    (void)state;
    const char *sets[] = {"coil.height=17.3 mm", "magnet.thickness=4 mm", "limits.j_rms_max=3 A/mm2"};
    vc_design_file *a = NULL, *b = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", sets, 3, &a, &err), VC_OK);
    char *ini = vc_design_to_ini(a);
    assert_non_null(ini);
    char *path = vc_test_tmpfile(ini, ".ini");
    vc_status s = vc_design_load(path, NULL, 0, &b, &err);
    if (s != VC_OK)
        fail_msg("%s:%d: %s", err.file, err.line, err.msg);
    int n = vc_design_n_keys();
    for (int i = 0; i < n; i++) {
        const vc_key *k = vc_design_key(i);
        const char *fa = (const char *)&a->d + k->offset, *fb = (const char *)&b->d + k->offset;
        if (k->type == VC_KEY_QTY) {
            double va = *(const double *)fa, vb = *(const double *)fb;
            /* %.6g in the display unit: 6 significant digits survive */
            if (vc_test_reldiff(va, vb) > 5e-6)
                fail_msg("%s.%s: %.17g vs %.17g", k->section, k->name, va, vb);
        } else if (k->type == VC_KEY_STR) {
            assert_string_equal(fa, fb);
        } else {
            assert_int_equal(*(const int *)fa, *(const int *)fb);
        }
    }
    assert_true(vc_test_reldiff(b->d.limits.j_rms_max_A_per_m2, 3e6) < 1e-12);
    unlink(path);
    free(path);
    free(ini);
    vc_design_free(&a);
    vc_design_free(&b);
}

/* Every schema default parses, lies in its range, and every key has a meaning. */
static void test_schema_consistent(void **state)
{
    (void)state;
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_design_new(&df, &err), VC_OK);
    int n = vc_design_n_keys();
    assert_true(n > 50);
    for (int i = 0; i < n; i++) {
        const vc_key *k = vc_design_key(i);
        assert_true(strlen(k->meaning) > 10);
        assert_int_equal(vc_design_find(k->section, k->name), i); /* no duplicates */
        if (k->type == VC_KEY_QTY)
            assert_true(k->min < k->max);
    }
    /* required key missing is reported */
    assert_int_equal(vc_design_check(df, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.msg, "key.width"));
    vc_design_free(&df);
}

/* Path pieces: folder of a path, joining, and a design's data references. */
static void test_paths(void **state)
{
    (void)state;
    char b[VC_PATH_MAX];
    vc_path_dir("a/b/c.ini", b, sizeof b);
    assert_string_equal(b, "a/b");
    vc_path_dir("c.ini", b, sizeof b);
    assert_string_equal(b, "");
    vc_path_dir("/c.ini", b, sizeof b);
    assert_string_equal(b, "/");
    assert_int_equal(vc_path_join("a/b", "x.csv", b, sizeof b, NULL), VC_OK);
    assert_string_equal(b, "a/b/x.csv");
    assert_int_equal(vc_path_join("a/b/", "x.csv", b, sizeof b, NULL), VC_OK);
    assert_string_equal(b, "a/b/x.csv");
    assert_int_equal(vc_path_join("a/b", "/abs/x.csv", b, sizeof b, NULL), VC_OK);
    assert_string_equal(b, "/abs/x.csv");
    assert_int_equal(vc_path_join("", "x.csv", b, sizeof b, NULL), VC_OK);
    assert_string_equal(b, "x.csv");
    char small[8];
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_path_join("abcd", "efgh", small, sizeof small, &err), VC_ERR_INPUT);
    assert_int_equal(vc_path_data_ref("/d", "base", "materials", "1010", ".csv", b, sizeof b, NULL),
                     VC_OK);
    assert_string_equal(b, "/d/materials/1010.csv");
    assert_int_equal(vc_path_data_ref("/d", "base", "materials", "m/x.csv", ".csv", b, sizeof b, NULL),
                     VC_OK);
    assert_string_equal(b, "base/m/x.csv");
}

/* The data directory: VCOIL_DATA first (refused when no folder), ./data in the source
 * tree, else beside the binary (PREFIX/bin -> PREFIX/share/vcoil). */
static void test_data_dir(void **state)
{
    (void)state;
    char b[VC_PATH_MAX], root[] = "/tmp/vc_datadir_XXXXXX", cwd[VC_PATH_MAX];
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_path_data_dir("/nonexistent/vcoil", NULL, b, sizeof b, &err), VC_ERR_INPUT);
    assert_non_null(strstr(err.file, "/nonexistent/vcoil"));
    assert_int_equal(vc_path_data_dir("tests", "/x/bin/vcoil", b, sizeof b, NULL), VC_OK);
    assert_string_equal(b, "tests");
    assert_int_equal(vc_path_data_dir(NULL, "/x/bin/vcoil", b, sizeof b, NULL), VC_OK);
    assert_string_equal(b, "data"); /* the tests run from the source tree */
    assert_non_null(mkdtemp(root));
    char p[VC_PATH_MAX];
    snprintf(p, sizeof p, "%s/share/vcoil/materials", root);
    assert_int_equal(vc_mkdir_p(p, NULL), VC_OK);
    snprintf(p, sizeof p, "%s/bin", root);
    assert_int_equal(vc_mkdir_p(p, NULL), VC_OK);
    assert_non_null(getcwd(cwd, sizeof cwd));
    assert_int_equal(chdir(root), 0);
    snprintf(p, sizeof p, "%s/bin/vcoil", root);
    vc_status s = vc_path_data_dir(NULL, p, b, sizeof b, NULL);
    char want[VC_PATH_MAX];
    snprintf(want, sizeof want, "%s/bin/../share/vcoil", root);
    int same = strcmp(b, want) == 0;
    vc_status s2 = vc_path_data_dir(NULL, "/nowhere/bin/vcoil", p, sizeof p, NULL);
    assert_int_equal(chdir(cwd), 0);
    assert_int_equal(vc_test_rmtree(root), 0);
    assert_int_equal(s, VC_OK);
    assert_true(same);
    assert_int_equal(s2, VC_OK);
    assert_string_equal(p, "data"); /* nothing found: the old working-directory rule */
}

/* A design's file references resolve at load: relative paths against the design's
 * folder, bare names under the data directory; --set re-resolves. */
static void test_design_files(void **state)
{
    (void)state;
    char dir[] = "/tmp/vc_design_files_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[VC_PATH_MAX], want[VC_PATH_MAX];
    snprintf(path, sizeof path, "%s/key.ini", dir);
    const char *text = "[key]\nwidth = 14 mm\n[iron]\nmaterial = mats/steel.csv\n"
                       "[optim]\nprofiles = soft, p/a.csv, b.csv\n";
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_file_write_all(path, text, strlen(text), &err), VC_OK);
    vc_design_file *df = NULL;
    assert_int_equal(vc_design_load_data(path, NULL, 0, "/opt/share/vcoil", &df, &err), VC_OK);
    assert_string_equal(df->d.files.dir, dir);
    snprintf(want, sizeof want, "%s/mats/steel.csv", dir);
    assert_string_equal(df->d.files.iron, want);
    assert_string_equal(df->d.files.wire, "/opt/share/vcoil/wires/iec60317_grade1.csv");
    assert_string_equal(df->d.files.action, "/opt/share/vcoil/actions/grand.ini");
    char prof[4][VC_PATH_MAX];
    assert_int_equal(vc_design_profiles(df, prof, 4, &err), 3);
    assert_string_equal(prof[0], "soft");
    snprintf(want, sizeof want, "%s/p/a.csv", dir);
    assert_string_equal(prof[1], want);
    snprintf(want, sizeof want, "%s/b.csv", dir);
    assert_string_equal(prof[2], want);
    assert_int_equal(vc_design_set(df, "iron.material=1008", 1, &err), VC_OK);
    assert_string_equal(df->d.files.iron, "/opt/share/vcoil/materials/1008.csv");
    /* a path given by --set is the command line's: from the working directory */
    assert_int_equal(vc_design_set(df, "iron.material=mats/cli.csv", 2, &err), VC_OK);
    assert_string_equal(df->d.files.iron, "mats/cli.csv");
    assert_int_equal(vc_design_set(df, "optim.profiles=q/c.csv", 3, &err), VC_OK);
    assert_int_equal(vc_design_profiles(df, prof, 4, &err), 1);
    assert_string_equal(prof[0], "q/c.csv");
    vc_design_free(&df);
    /* without a data directory: the working directory's data/, as before */
    assert_int_equal(vc_design_load(path, NULL, 0, &df, &err), VC_OK);
    assert_string_equal(df->d.files.wire, "data/wires/iec60317_grade1.csv");
    vc_design_free(&df);
    assert_int_equal(vc_test_rmtree(dir), 0);
}

/* The schema's allowed words for key sec.name, joined from a module's _str. */
static void check_choice_key(const char *sec, const char *name, const char *(*str)(int), int n)
{
    char joined[160] = "";
    for (int k = 0; k < n; k++) {
        strcat(joined, k ? "|" : "");
        strcat(joined, str(k));
    }
    const vc_key *key = vc_design_key(vc_design_find(sec, name));
    assert_non_null(key);
    if (strcmp(key->choices, joined) != 0)
        fail_msg("%s.%s: schema '%s', module names '%s'", sec, name, key->choices, joined);
}
static const char *b_str(int k) { return vc_b_formula_str((vc_b_formula)k); }
static const char *outer_str(int k) { return vc_fem_outer_str((vc_fem_outer)k); }
static const char *opt_str(int k) { return vc_optimizer_str((vc_optimizer)k); }
static const char *sym_str(int k) { return vc_symmetry_str((vc_symmetry)k); }
static const char *obj_str(int k) { return vc_objective_kind_str((vc_objective_kind)k); }

/* One encoding per choice: the schema's words are the modules' names in value order,
 * _parse inverts _str, bad words are refused naming the choices, and a design file's
 * word lands as the enum value. */
static void test_choices(void **state)
{
    (void)state;
    check_choice_key("magnet", "b_formula", b_str, 2);
    check_choice_key("fem", "outer", outer_str, 2);
    check_choice_key("optim", "optimizer", opt_str, 3);
    check_choice_key("fem", "symmetry", sym_str, 3);      /* mesh's own _str */
    check_choice_key("optim", "objective", obj_str, 3);   /* optim's own _str */
    vc_error err;
    vc_error_clear(&err);
    for (int k = 0; k < 3; k++) {
        vc_optimizer o = VC_OPTIMIZER_BOTH;
        assert_int_equal(vc_optimizer_parse(vc_optimizer_str((vc_optimizer)k), &o, &err), VC_OK);
        assert_int_equal(o, k);
        vc_symmetry sy;
        assert_int_equal(vc_symmetry_parse(sym_str(k), &sy), VC_OK);
        assert_int_equal(sy, k);
    }
    vc_b_formula b = VC_B_CIRCUIT;
    assert_int_equal(vc_b_formula_parse("paper", &b, &err), VC_OK);
    assert_int_equal(b, VC_B_PAPER);
    assert_int_equal(vc_b_formula_parse("Paper", &b, &err), VC_ERR_INPUT);
    assert_string_equal(err.msg, "magnet.b_formula: 'Paper' is not circuit or paper");
    assert_int_equal(b, VC_B_PAPER); /* untouched on failure */
    vc_fem_outer fo;
    assert_int_equal(vc_fem_outer_parse("circle", &fo, &err), VC_ERR_INPUT);
    assert_string_equal(vc_optimizer_str((vc_optimizer)7), "?");
    vc_optimizer vo;
    assert_int_equal(vc_optimizer_parse("all", &vo, &err), VC_ERR_INPUT);
    assert_string_equal(err.msg, "--optimizer: 'all' is not nlopt, ipopt or both"); /* size's words */

    const char *sets[] = {"magnet.b_formula=paper", "fem.outer=open", "optim.optimizer=ipopt",
                          "fem.symmetry=full", "optim.local=mma"};
    vc_design_file *df = NULL;
    assert_int_equal(vc_design_load("data/designs/grand_key.ini", sets, 5, &df, &err), VC_OK);
    assert_int_equal(df->d.magnet.b_formula, VC_B_PAPER);
    assert_int_equal(df->d.fem.outer, VC_OUTER_OPEN);
    assert_int_equal(df->d.optim.optimizer, VC_OPTIMIZER_IPOPT);
    assert_int_equal(df->d.fem.symmetry, VC_SYM_FULL);
    assert_int_equal(df->d.optim.local, VC_LOCAL_MMA);
    vc_design_free(&df);

    /* the firmware's filter and law words (control.h) */
    vc_ctl_opts co;
    vc_ctl_opts_default(&co);
    const char *words[] = {"lr1", "kalman", "lr"};
    for (int k = 0; k < 3; k++) {
        assert_int_equal(vc_ctl_filter_parse(words[k], &co, &err), VC_OK);
        assert_string_equal(vc_ctl_filter_str(&co), words[k]);
    }
    assert_int_equal(co.lr_degree, 2);
    assert_int_equal(vc_ctl_filter_parse("lr1", &co, &err), VC_OK);
    assert_int_equal(co.filter, VC_FW_FILTER_LR);
    assert_int_equal(co.lr_degree, 1);
    assert_int_equal(vc_ctl_filter_parse("lr2", &co, &err), VC_ERR_USAGE);
    assert_string_equal(err.msg, "--filter: 'lr2' is not lr, lr1 or kalman");
    vc_fw_law law = VC_FW_LAW_ZOH;
    assert_int_equal(vc_ctl_law_parse("eq9", &law, &err), VC_OK);
    assert_int_equal(law, VC_FW_LAW_EQ9);
    assert_string_equal(vc_ctl_law_str(law), "eq9");
    assert_string_equal(vc_ctl_law_str(VC_FW_LAW_ZOH), "zoh");
    assert_int_equal(vc_ctl_law_parse("eq8", &law, &err), VC_ERR_USAGE);
    assert_string_equal(err.msg, "--law: 'eq8' is not zoh or eq9");
}

/* The INI editor: a present key replaced in place (indentation, other lines and
 * comments kept), a missing key added after its section's last key, a missing section
 * appended; the result loads with the new values. */
static void test_edit_ini(void **state)
{
    (void)state;
    const char *text = "; my key\n[key]\nwidth = 14 mm ; budget\n\n[coil]\n  turns = 200 ; old\n"
                       "height = 19.8 mm\n[drive]\nsupply_voltage = 15 V\n";
    const char *keys[] = {"coil.turns", "coil.thickness", "plant.r", "coil.clearance"};
    const char *vals[] = {"218", "2.2 mm", "12.6 ohm", "1 mm"};
    char *t = vc_design_edit_ini(text, 4, keys, vals, "edited");
    assert_non_null(t);
    assert_string_equal(t, "; my key\n[key]\nwidth = 14 mm ; budget\n\n[coil]\n  turns = 218 ; edited\n"
                           "height = 19.8 mm\nthickness = 2.2 mm ; edited\nclearance = 1 mm ; edited\n"
                           "[drive]\nsupply_voltage = 15 V\n\n[plant]\nr = 12.6 ohm ; edited\n");
    vc_design_file *df = NULL;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_design_new(&df, &err), VC_OK);
    if (vc_design_parse_string(df, t, "edited", &err) != VC_OK)
        fail_msg("%s:%d: %s", err.file, err.line, err.msg);
    assert_int_equal(df->d.coil.turns, 218);
    assert_true(fabs(df->d.coil.thickness_m - 2.2e-3) < 1e-15);
    assert_true(fabs(df->d.plant.r_ohm - 12.6) < 1e-12);
    vc_design_free(&df);
    free(t);
    const char *many[VC_INI_EDIT_MAX + 1];
    for (int k = 0; k <= VC_INI_EDIT_MAX; k++)
        many[k] = "coil.turns";
    assert_null(vc_design_edit_ini(text, VC_INI_EDIT_MAX + 1, many, many, NULL));
}

/* magnet.br and mu_rec that magnet.grade set are marked as derived from it (design
 * show names the grade and its table, not "default"); a later grade replaces them,
 * a cleared grade gives the defaults back, and a given br stays the user's. */
static void test_grade_derived(void **state)
{
    (void)state;
    char *text = NULL;
    size_t len = 0;
    vc_error err;
    vc_error_clear(&err);
    assert_int_equal(vc_file_read_all("data/designs/grand_key.ini", &text, &len, &err), VC_OK);
    char *br = strstr(text, "\nbr = "), *mu = strstr(text, "\nmu_rec = ");
    assert_non_null(br);
    assert_non_null(mu);
    br[1] = ';'; /* comment out the given Br and mu_rec: the grade (N42) sets them */
    mu[1] = ';';
    char *path = vc_test_tmpfile(text, ".ini");
    free(text);
    int ig = vc_design_find("magnet", "grade"), ib = vc_design_find("magnet", "br"),
        im = vc_design_find("magnet", "mu_rec");
    struct { const char *sets[2]; int n; double br; vc_origin o; } t[] = {
        {{NULL, NULL}, 0, 1.30, VC_ORIGIN_DERIVED},                     /* N42's row */
        {{"magnet.grade=N52", NULL}, 1, 1.46, VC_ORIGIN_DERIVED},       /* N52's row */
        {{"magnet.grade=N52", "magnet.grade="}, 2, 1.3, VC_ORIGIN_DEFAULT}, /* schema default */
        {{"magnet.grade=N52", "magnet.br=1.45 T"}, 2, 1.45, VC_ORIGIN_SET},
    };
    for (size_t k = 0; k < sizeof t / sizeof t[0]; k++) {
        vc_design_file *df = NULL;
        if (vc_design_load(path, t[k].sets, t[k].n, &df, &err) != VC_OK)
            fail_msg("case %zu: %s", k, err.msg);
        if (df->origin[ib] != t[k].o || vc_test_reldiff(df->d.magnet.br_T, t[k].br) > 1e-12)
            fail_msg("case %zu: br %g T origin %s", k, df->d.magnet.br_T, vc_origin_str(df->origin[ib]));
        if (t[k].o == VC_ORIGIN_DERIVED) {
            assert_int_equal(df->line[ib], ig);
            assert_int_equal(df->origin[im], VC_ORIGIN_DERIVED);
            assert_int_equal(df->line[im], ig);
        }
        vc_design_free(&df);
    }
    unlink(path);
    free(path);
}

int main(void)
{
    gsl_set_error_handler_off(); /* the library's precondition (docs/architecture.md) */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grand_key),
        cmocka_unit_test(test_set_overrides),
        cmocka_unit_test(test_bad_corpus),
        cmocka_unit_test(test_long_lines),
        cmocka_unit_test(test_to_ini_round_trip),
        cmocka_unit_test(test_schema_consistent),
        cmocka_unit_test(test_paths),
        cmocka_unit_test(test_data_dir),
        cmocka_unit_test(test_design_files),
        cmocka_unit_test(test_choices),
        cmocka_unit_test(test_grade_derived),
        cmocka_unit_test(test_edit_ini),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

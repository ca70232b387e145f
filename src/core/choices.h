/* choices.h - the choices a design file makes, one encoding each. Every choice is an
 * X-macro list of (constant, name) in value order; from it come the enum (here, or in
 * the owning module's header through VC_CHOICE_ENUM), the design schema's allowed
 * words ("a|b|c", VC_CHOICE_NAMES) and the names _str and _parse use. A design stores
 * a choice as its enum value, so the order lives in the list alone. */
#ifndef VC_CORE_CHOICES_H
#define VC_CORE_CHOICES_H

#include "core/error.h"

#define VC_CHOICE_ENUM(id, name) id,
#define VC_CHOICE_STR(id, name) name,
#define VC_CHOICE_BAR(id, name) "|" name
/* "a|b|c" as a string constant (the schema's choices). */
#define VC_CHOICE_NAMES(list) (list(VC_CHOICE_BAR) + 1)

/* Index of `word` among names[0..n-1], -1 if none. */
int vc_choice_find(const char *const *names, int n, const char *word);
/* VC_ERR_INPUT "what: 'word' is not a, b or c" unless word is one of the names. */
vc_status vc_choice_parse(const char *what, const char *const *names, int n, const char *word,
                          int *out, vc_error *err);
/* names[v], "?" when v is outside 0..n-1. */
const char *vc_choice_str(const char *const *names, int n, int v);

/* magnet.b_formula: the analytic gap field. circuit: B = Br / (1 + mu_rec e / (2 D)),
 * two magnets in series with ideal iron; paper: B = Br / (1 + e / D), the paper's
 * eq. (6) as printed (docs/architecture.md, "Numerics"). */
#define VC_B_FORMULA_LIST(X) X(VC_B_CIRCUIT, "circuit") X(VC_B_PAPER, "paper")
typedef enum { VC_B_FORMULA_LIST(VC_CHOICE_ENUM) } vc_b_formula;
const char *vc_b_formula_str(vc_b_formula f);
vc_status vc_b_formula_parse(const char *s, vc_b_formula *out, vc_error *err);

/* fem.outer: A = 0 on a large box, or the exact open boundary on a circle. */
#define VC_FEM_OUTER_LIST(X) X(VC_OUTER_BOX, "box") X(VC_OUTER_OPEN, "open")
typedef enum { VC_FEM_OUTER_LIST(VC_CHOICE_ENUM) } vc_fem_outer;
const char *vc_fem_outer_str(vc_fem_outer o);
vc_status vc_fem_outer_parse(const char *s, vc_fem_outer *out, vc_error *err);

/* optim.optimizer and size --optimizer: which solver(s) the sizing runs. */
#define VC_OPTIMIZER_LIST(X) \
    X(VC_OPTIMIZER_NLOPT, "nlopt") X(VC_OPTIMIZER_IPOPT, "ipopt") X(VC_OPTIMIZER_BOTH, "both")
typedef enum { VC_OPTIMIZER_LIST(VC_CHOICE_ENUM) } vc_optimizer;
const char *vc_optimizer_str(vc_optimizer o);
vc_status vc_optimizer_parse(const char *s, vc_optimizer *out, vc_error *err);

/* optim.field and size --field: the sizing's Kf from eq. 6-7 (analytic) or from the
 * FEM in the loop (fem; docs/sizing.md). */
#define VC_FIELD_LIST(X) X(VC_FIELD_ANALYTIC, "analytic") X(VC_FIELD_FEM, "fem")
typedef enum { VC_FIELD_LIST(VC_CHOICE_ENUM) } vc_field;
const char *vc_field_str(vc_field f);
vc_status vc_field_parse(const char *s, vc_field *out, vc_error *err);

/* Choices whose enum lives in the module that uses it (mesh/mesh.h vc_symmetry,
 * optim/optim.h vc_objective_kind, vc_global_kind, vc_local_kind): the lists are
 * here so that the schema below those modules names them in the same order. */
#define VC_SYMMETRY_LIST(X) X(VC_SYM_QUARTER, "quarter") X(VC_SYM_HALF, "half") X(VC_SYM_FULL, "full")
#define VC_OBJECTIVE_LIST(X) X(VC_OBJ_SUM, "sum") X(VC_OBJ_MAX, "max") X(VC_OBJ_WEIGHTED, "weighted")
#define VC_GLOBAL_LIST(X) X(VC_GLOBAL_CRS2, "crs2") X(VC_GLOBAL_ISRES, "isres")
#define VC_LOCAL_LIST(X) X(VC_LOCAL_SLSQP, "slsqp") X(VC_LOCAL_MMA, "mma")

/* actuator.kind: the paper's flat coil between magnet walls, or a round voice
 * coil in an annular gap (docs/round.md); round.magnet: an axially magnetised
 * disc under a pole piece in a cup, or a radially magnetised ring on the cup's
 * wall facing a core. A design stores them as int. */
#define VC_ACTUATOR_KIND_LIST(X) X(VC_KIND_FLAT, "flat") X(VC_KIND_ROUND, "round")
#define VC_ROUND_MAGNET_LIST(X) X(VC_ROUND_DISC, "disc") X(VC_ROUND_RING, "ring")
typedef enum { VC_ACTUATOR_KIND_LIST(VC_CHOICE_ENUM) } vc_actuator_kind;
typedef enum { VC_ROUND_MAGNET_LIST(VC_CHOICE_ENUM) } vc_round_magnet;

#endif

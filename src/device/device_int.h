/* device_int.h - the device layer's kind interface (docs/architecture.md, "Device
 * layer"): what a kind implements. A new kind adds one ops table here and its file. */
#ifndef VC_DEVICE_INT_H
#define VC_DEVICE_INT_H

#include "device/device.h"

typedef struct {
    const char *name;
    /* fill dev->model (and dev->kf_analytic, dev->l_analytic) from dev->d */
    vc_status (*build)(vc_device *dev, vc_error *err);
    /* the FEM at (x, i) */
    vc_status (*solve)(vc_device *dev, double x_m, int use_design_current, double i_A,
                       vc_device_point *out, vc_error *err);
    /* the coupled solve at (x, i) */
    vc_status (*coupled)(vc_device *dev, double x_m, double i_A, vc_device_coupled *out,
                         vc_error *err);
    void (*release)(vc_device *dev); /* the kind's state */
    int l_end_turns; /* 1: its solve's L has the end turns and its Kf the end effect along
                        the key (the flat kind's planar section over a length); 0: the
                        section is the whole device (round, axisymmetric) */
    vc_device_engines engines; /* the FEM and the analytic circuit it runs on */
} vc_device_ops;

struct vc_device {
    const vc_device_ops *ops;
    vc_design d;
    vc_device_opts o;
    vc_device_plant model, plant, control;
    double kf_analytic, l_analytic, i_design_A;
    int kfx_measured;  /* plant.kfx's comment names a `vcoil fit kfx` record */
    void *state; /* the kind's (flat: the FEM actuator at rest) */
};

extern const vc_device_ops vc_device_flat_ops;
extern const vc_device_ops vc_device_round_ops;

/* Set v with a note (printf format). */
void vc_device_value_set(vc_device_value *v, double value, vc_device_source s, const char *fmt,
                         ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

#endif

/* consts.h - physical constants, in one place (CODATA 2018; IEC 60028). */
#ifndef VC_CORE_CONSTS_H
#define VC_CORE_CONSTS_H

#define VC_PI 3.14159265358979323846
/* Vacuum permeability; 4 pi 1e-7 to 1e-9 relative since the 2019 SI. */
#define VC_MU0 1.25663706212e-6
/* Standard gravity (m/s2). */
#define VC_G0 9.80665
/* 20 degC in kelvin: the reference temperature of copper data. */
#define VC_T20_K 293.15
#define VC_T0_K 273.15

#endif

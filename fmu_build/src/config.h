/* Build-time configuration of the VibroDrive FMU.
 *
 * The number of modules is a compile-time constant so that a chain of another
 * length is one flag away (-DN_MODULES=5); fmu_build/build.py passes the same
 * number to the modelDescription generator. */
#ifndef VIBRODRIVE_CONFIG_H
#define VIBRODRIVE_CONFIG_H

#ifndef N_MODULES
#define N_MODULES 3
#endif

#if N_MODULES < 1 || N_MODULES > 99
#error "N_MODULES must be between 1 and 99 (value references reserve two digits)"
#endif

#define MODEL_IDENTIFIER_STRING "VibroDrive_ThreeModuleSystem"

/* The GUID ties the binary to its modelDescription.xml; build.py reads it from
 * here, so it exists in one place only.  Change it whenever the interface does. */
#define MODEL_GUID "{5f2d7a0e-3c1b-4e8e-9a57-1b2c3d4e5f60}"

#endif

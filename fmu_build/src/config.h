/* Build-time configuration of the VibroDrive FMU.
 *
 * The number of modules is a compile-time constant so that a chain of another
 * length is one flag away (`build.py --modules 5`); build.py writes the number
 * into the copy of this file it ships in sources/, beside the modelDescription
 * it generates for the same number. */
#ifndef VIBRODRIVE_CONFIG_H
#define VIBRODRIVE_CONFIG_H

#ifndef N_MODULES
#define N_MODULES 3
#endif

#if N_MODULES < 1 || N_MODULES > 99
#error "N_MODULES must be between 1 and 99 (value references reserve two digits)"
#endif

#define MODEL_IDENTIFIER_STRING "VibroDrive_ThreeModuleSystem"

/* The GUID ties the binary to its modelDescription.xml.  build.py derives it
 * from the modelDescription it writes (so it changes with the interface and with
 * N_MODULES) and writes it, with N_MODULES, into the config.h it ships in
 * sources/; this default serves builds that bypass build.py. */
#ifndef MODEL_GUID
#define MODEL_GUID "{00000000-0000-0000-0000-000000000000}"
#endif

#endif

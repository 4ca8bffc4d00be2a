/* FMU state: a copy of everything an instance computes with, and its
 * serialized form, shared by the FMI 2.0 and 3.0 layers.
 *
 * The serialized form is a header (magic, format version, GUID, chain length,
 * payload size) and the payload; a state from another build, another chain
 * length or another format is refused with a message, never read. */
#ifndef VIBRODRIVE_FMUSTATE_H
#define VIBRODRIVE_FMUSTATE_H

#include <stdbool.h>
#include <stddef.h>

#include "model.h"
#include "solver.h"

#define FMUSTATE_FORMAT_VERSION 2u /* 2: the solver's sensitivities */

/* What an instance owns apart from its name, callbacks and API state. */
typedef struct {
    Model model;
    Solver solver;
    double start_time;
    bool initialized;   /* ExitInitializationMode has run: solver and modes are valid */
} Core;

/* An FMU state handed to the importer: a tagged copy of the core. */
typedef struct {
    unsigned magic;
    Core core;
} Snapshot;

Snapshot *snapshot_new(const Core *core);   /* NULL when out of memory */
bool snapshot_valid(const Snapshot *s);     /* tag check against foreign pointers */
void snapshot_free(Snapshot *s);

size_t fmustate_serialized_size(void);
/* Writes the serialized state into buf (of length len >= fmustate_serialized_size()). */
bool fmustate_serialize(const Core *core, unsigned char *buf, size_t len, char *msg, size_t msglen);
/* Reads a serialized state into *core; false with a message for a foreign one. */
bool fmustate_deserialize(Core *core, const unsigned char *buf, size_t len, char *msg, size_t msglen);

#endif

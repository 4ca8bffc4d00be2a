/* FMU state get/set/serialize; see fmustate.h. */
#include "fmustate.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SNAPSHOT_MAGIC 0x56445354u /* "VDST" */
static const char serial_magic[8] = {'V', 'I', 'B', 'R', 'O', 'F', 'M', 'S'};

/* Fixed-size header; integers little-endian, written byte by byte. */
#define GUID_FIELD 64
#define HEADER_SIZE (8 + 4 + GUID_FIELD + 4 + 4)

Snapshot *snapshot_new(const Core *core) {
    Snapshot *s = malloc(sizeof *s);
    if (!s) return NULL;
    s->magic = SNAPSHOT_MAGIC;
    s->core = *core;
    return s;
}

bool snapshot_valid(const Snapshot *s) { return s && s->magic == SNAPSHOT_MAGIC; }

void snapshot_free(Snapshot *s) {
    if (!s) return;
    s->magic = 0; /* a freed state used again is recognised (while the memory lasts) */
    free(s);
}

size_t fmustate_serialized_size(void) { return HEADER_SIZE + sizeof(Core); }

static void put_u32(unsigned char *p, uint32_t v) {
    for (int k = 0; k < 4; k++) p[k] = (unsigned char)(v >> (8 * k));
}

static uint32_t get_u32(const unsigned char *p) {
    uint32_t v = 0;
    for (int k = 0; k < 4; k++) v |= (uint32_t)p[k] << (8 * k);
    return v;
}

bool fmustate_serialize(const Core *core, unsigned char *buf, size_t len, char *msg, size_t msglen) {
    if (len < fmustate_serialized_size()) {
        snprintf(msg, msglen, "buffer of %zu bytes is smaller than the serialized state (%zu bytes)", len,
                 fmustate_serialized_size());
        return false;
    }
    memset(buf, 0, HEADER_SIZE);
    memcpy(buf, serial_magic, 8);
    put_u32(buf + 8, FMUSTATE_FORMAT_VERSION);
    strncpy((char *)buf + 12, MODEL_GUID, GUID_FIELD - 1);
    put_u32(buf + 12 + GUID_FIELD, N_MODULES);
    put_u32(buf + 16 + GUID_FIELD, (uint32_t)sizeof(Core));
    memcpy(buf + HEADER_SIZE, core, sizeof(Core));
    return true;
}

/* A payload with the right header can still be corrupted: a bool that is not
 * 0 or 1 is undefined behaviour once read, and a mode, dense-output count or
 * non-finite time would make the solver index out of range or run forever
 * (found by the API fuzzer).  The bools are checked as bytes, before the
 * payload becomes a Core; the rest on a copy. */
static bool payload_valid(const unsigned char *p) {
    static const size_t flags[] = {
        offsetof(Core, initialized),
        offsetof(Core, model) + offsetof(Model, p) + offsetof(Parameters, tolerance_set),
        offsetof(Core, model) + offsetof(Model, inputs_changed),
        offsetof(Core, model) + offsetof(Model, absolute_phase),
        offsetof(Core, model) + offsetof(Model, inputs_zero),
        offsetof(Core, model) + offsetof(Model, sensitivities_restart),
        offsetof(Core, solver) + offsetof(Solver, k1_valid),
        offsetof(Core, solver) + offsetof(Solver, dense_valid),
        offsetof(Core, solver) + offsetof(Solver, event_pending),
    };
    for (size_t k = 0; k < sizeof flags / sizeof flags[0]; k++)
        if (p[flags[k]] > 1) return false;
    Core c;
    memcpy(&c, p, sizeof c);
    const Model *m = &c.model;
    const Solver *s = &c.solver;
    char unused[8];
    if (!model_check_parameters(&m->p, unused, sizeof unused) && c.initialized) return false;
    if (!isfinite(m->time) || !isfinite(m->t_base) || !isfinite(c.start_time) || !isfinite(s->t)) return false;
    if (!isfinite(s->t_seg)) return false;
    for (int i = 0; i < N_STATES; i++)
        if (!isfinite(m->y[i]) || !isfinite(s->y[i])) return false;
    for (int i = 0; i < N_MODULES; i++)
        if (m->mode[i] < MODE_BACKWARD || m->mode[i] > MODE_FORWARD || m->switches[i] < 0) return false;
    if (m->grazing_switches < 0) return false;
    /* the sensitivities: each matrix finite (NaN would pass silently into every output) */
    const double *mats[] = {s->S_seg, s->S_out};
    for (size_t k = 0; k < sizeof mats / sizeof mats[0]; k++)
        for (int q = 0; q < N_SENS * N_SENS; q++)
            if (!isfinite(mats[k][q])) return false;
    if (s->n_dense < 0 || s->n_dense > N_STATES || s->events_at_instant < 0) return false;
    if (s->dense_valid && !(s->h_dense > 0)) return false;
    return true;
}

bool fmustate_deserialize(Core *core, const unsigned char *buf, size_t len, char *msg, size_t msglen) {
    if (len < HEADER_SIZE || memcmp(buf, serial_magic, 8) != 0) {
        snprintf(msg, msglen, "not a serialized VibroDrive FMU state (%zu bytes, no VibroDrive header)", len);
        return false;
    }
    uint32_t version = get_u32(buf + 8);
    if (version != FMUSTATE_FORMAT_VERSION) {
        snprintf(msg, msglen, "serialized state has format version %u, this FMU reads version %u", version,
                 FMUSTATE_FORMAT_VERSION);
        return false;
    }
    char guid[GUID_FIELD + 1];
    memcpy(guid, buf + 12, GUID_FIELD);
    guid[GUID_FIELD] = '\0';
    if (strcmp(guid, MODEL_GUID) != 0) {
        snprintf(msg, msglen, "serialized state is from the FMU with GUID %s, this is %s", guid, MODEL_GUID);
        return false;
    }
    uint32_t n = get_u32(buf + 12 + GUID_FIELD);
    if (n != N_MODULES) {
        snprintf(msg, msglen, "serialized state is of a chain of %u modules, this FMU has %d", n, N_MODULES);
        return false;
    }
    uint32_t size = get_u32(buf + 16 + GUID_FIELD);
    if (size != sizeof(Core) || len != HEADER_SIZE + (size_t)size) {
        snprintf(msg, msglen, "serialized state has %zu bytes with a payload of %u, expected %zu", len, size,
                 fmustate_serialized_size());
        return false;
    }
    if (!payload_valid(buf + HEADER_SIZE)) {
        snprintf(msg, msglen, "serialized state is corrupted (a flag, mode, count or value out of range)");
        return false;
    }
    memcpy(core, buf + HEADER_SIZE, sizeof(Core));
    return true;
}

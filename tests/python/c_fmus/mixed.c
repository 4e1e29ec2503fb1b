/*
 * "Mixed": a small FMI 2.0 Co-Simulation FMU written against the standard's own headers
 * (fmi2Functions.h as fmi-sys ships them), built by tests/python/test_fmpy_bits.py to compare
 * `cosim simulate` with `fmpy simulate` bit for bit on Real, Integer and Boolean variables.
 *
 * Variables (value references per base type):
 *   Real    0 u       input, continuous          Real    1 y      output: y += h u cos(t) gain
 *   Real    2 gain    parameter, fixed (1.5)     Real    3 energy local: gain y^2 / 2
 *   Integer 0 n       input, discrete            Integer 1 count  output: count += n + 1
 *   Boolean 0 b       input, discrete            Boolean 1 odd    output: (count odd) xor b
 * y and count change in fmi2DoStep (t is the step's start); odd and energy are computed when
 * read, from the current count, b and y. Nothing else is supported: FMU states, input
 * derivatives and asynchronous steps return fmi2Error.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define GUID "{6d1b2f1e-6a55-4bfb-9c1a-3c2b7a5e0001}"

typedef struct {
    fmi2CallbackFunctions cb;
    char *name;
    double t, u, y, gain;
    int n, count, b;
} Mixed;

static fmi2Status fail(Mixed *m, const char *message) {
    if (m && m->cb.logger) m->cb.logger(m->cb.componentEnvironment, m->name, fmi2Error, "logStatusError", "%s", message);
    return fmi2Error;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)c, (void)on, (void)n, (void)cat;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible,
                              fmi2Boolean logging) {
    (void)res, (void)visible, (void)logging;
    if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) return NULL;
    Mixed *m = calloc(1, sizeof(Mixed));
    if (!m) return NULL;
    memcpy((void *)&m->cb, cb, sizeof *cb);
    m->name = strdup(name ? name : "");
    m->gain = 1.5;
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    Mixed *m = c;
    if (m) free(m->name);
    free(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol,
                               fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop) {
    (void)tol_defined, (void)tol, (void)stop_defined, (void)stop;
    ((Mixed *)c)->t = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2Reset(fmi2Component c) {
    Mixed *m = c;
    m->t = m->u = m->y = 0;
    m->n = m->count = m->b = 0;
    m->gain = 1.5;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Mixed *m = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: v[i] = m->u; break;
        case 1: v[i] = m->y; break;
        case 2: v[i] = m->gain; break;
        case 3: v[i] = m->gain * m->y * m->y / 2; break;
        default: return fail(m, "unknown Real value reference");
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Mixed *m = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: v[i] = m->n; break;
        case 1: v[i] = m->count; break;
        default: return fail(m, "unknown Integer value reference");
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    Mixed *m = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: v[i] = m->b; break;
        case 1: v[i] = ((m->count % 2) != 0) != (m->b != 0); break;
        default: return fail(m, "unknown Boolean value reference");
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    (void)vr, (void)v;
    return n ? fail(c, "no String variables") : fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Mixed *m = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: m->u = v[i]; break;
        case 2: m->gain = v[i]; break;
        default: return fail(m, "Real value reference not settable");
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Mixed *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 0) return fail(m, "Integer value reference not settable");
        m->n = v[i];
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    Mixed *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 0) return fail(m, "Boolean value reference not settable");
        m->b = v[i] != 0;
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    (void)vr, (void)v;
    return n ? fail(c, "no String variables") : fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    Mixed *m = c;
    (void)no_prior;
    if (!(h > 0)) return fail(m, "communicationStepSize must be positive");
    m->y += h * m->u * cos(t) * m->gain;
    m->count += m->n + 1;
    m->t = t + h;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { return fail(c, "no asynchronous steps"); }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) {
    (void)s, (void)v;
    return fail(c, "no status");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    if (s != fmi2LastSuccessfulTime) return fail(c, "no such status");
    *v = ((Mixed *)c)->t;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) {
    (void)s, (void)v;
    return fail(c, "no status");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    if (s != fmi2Terminated) return fail(c, "no such status");
    *v = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) {
    (void)s, (void)v;
    return fail(c, "no status");
}

/* Unsupported capabilities (canGetAndSetFMUstate etc. are false in the model description). */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return fail(c, "no FMU states"); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return fail(c, "no FMU states"); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return fail(c, "no FMU states"); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)s, (void)n;
    return fail(c, "no FMU states");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)s, (void)b, (void)n;
    return fail(c, "no FMU states");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)b, (void)n, (void)s;
    return fail(c, "no FMU states");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real du[], fmi2Real dz[]) {
    (void)u, (void)nu, (void)z, (void)nz, (void)du, (void)dz;
    return fail(c, "no directional derivatives");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[]) {
    (void)vr, (void)n, (void)order, (void)v;
    return fail(c, "no input derivatives");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[]) {
    (void)vr, (void)n, (void)order, (void)v;
    return fail(c, "no output derivatives");
}

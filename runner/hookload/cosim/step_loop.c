/*
 * The stepping loop of the co-simulation master (runner/hookload/cosim/master.py) in C, for
 * runs whose FMUs are all compiled: the master instantiates and initialises the FMUs, then
 * hands this loop the FMI functions of each, its instance, the arrays of the values it
 * exchanges and records (the master's own), and steps whole stretches of the run in one call,
 * with no Python in between (runner/hookload/cosim/step_loop.py is its binding).
 *
 * A step t -> t + h is made as the master makes it, call for call: Gauss-Seidel writes a
 * member's inputs from the outputs its sources have now, steps it and reads its connected
 * outputs, member after member in stepping order; Jacobi writes every member's inputs, steps
 * every member and then reads every member's outputs.  t is START + k h with k the step's
 * index, rounded after the product and after the sum as Python rounds it (the two are separate
 * statements, so that no compiler fuses them into one multiply-add), so that the FMUs see the
 * same communication points.  After every EVERY-th step the recorded values
 * are read, reader after reader, into the master's columns.
 *
 * The types are those of FMI 2.0 (fmi2TypesPlatform.h: fmi2Real double, fmi2Integer and
 * fmi2Boolean int, fmi2ValueReference unsigned int, fmi2Status an int-sized enum).
 */
#define _POSIX_C_SOURCE 199309L
#include <stddef.h>
#include <time.h>

enum { REAL, INTEGER, BOOLEAN };
enum { DONE, SETTING, STEPPING, GETTING, RECORDING }; /* what a stretch ended in */
#define FMI2_WARNING 1

typedef int (*do_step_call)(void *, double, double, int);
typedef int (*get_real_call)(void *, const unsigned int *, size_t, double *);
typedef int (*get_integer_call)(void *, const unsigned int *, size_t, int *);
typedef int (*set_real_call)(void *, const unsigned int *, size_t, const double *);
typedef int (*set_integer_call)(void *, const unsigned int *, size_t, const int *);

/* Values of one type of one member: value references and an array of fmi2Real (REAL) or of
 * int (INTEGER, BOOLEAN). */
typedef struct {
    int type;
    size_t count;
    const unsigned int *references;
    void *values;
} loop_values;

/* Where an input's value comes from: a source's output values and the position in them. */
typedef struct {
    const loop_values *source;
    size_t position;
} loop_feed;

typedef struct {
    loop_values target;
    const loop_feed *feeds; /* one per target value */
} loop_input;

/* One FMU instance: its FMI functions (fmi2Get and fmi2Set by type: Real, Integer, Boolean). */
typedef struct {
    void *instance;
    void *do_step;
    void *get[3];
    void *set[3];
    size_t output_count;
    loop_values *outputs;
    size_t input_count;
    const loop_input *inputs;
} loop_member;

/* Recorded values of one type of one member, each into its column (one double per row). */
typedef struct {
    int member;
    loop_values read;
    double *const *columns;
} loop_reader;

typedef struct {
    size_t member_count;
    const loop_member *members; /* in stepping order */
    size_t reader_count;
    const loop_reader *readers;
    int jacobi;
    double start, step;
    long every;
    double *time;     /* the recorded rows' times; row 0 is the start, recorded before */
    double *do_step_s;  /* per member: seconds inside fmi2DoStep */
    double *exchange_s; /* per member: seconds in fmi2Set and fmi2Get of its inputs and outputs */
} loop_plan;

/* Where a stretch ended: the steps done in all (the index of the step under way if it failed),
 * and on a failure the member, what it was doing and the FMI status it returned. */
typedef struct {
    long steps;
    int member;
    int failed_in;
    int status;
} loop_outcome;

/* The layout of the structures above, which step_loop.py checks its ctypes mirrors against
 * (hookload_physics.kernel.check_layout): every field's name, offset and size, then an entry
 * without a name whose offset is the structure's size; laid out as hl_field_layout
 * (fmu_src/hookload_physics/layout.h). */
typedef struct {
    const char *name;
    size_t offset, size;
} loop_field_layout;

#define FIELD(type, field) {#field, offsetof(type, field), sizeof(((type *)0)->field)}
#define END(type) {NULL, sizeof(type), 0}

static const loop_field_layout VALUES_LAYOUT[] = {
    FIELD(loop_values, type), FIELD(loop_values, count), FIELD(loop_values, references), FIELD(loop_values, values),
    END(loop_values)};
static const loop_field_layout FEED_LAYOUT[] = {FIELD(loop_feed, source), FIELD(loop_feed, position), END(loop_feed)};
static const loop_field_layout INPUT_LAYOUT[] = {FIELD(loop_input, target), FIELD(loop_input, feeds), END(loop_input)};
static const loop_field_layout MEMBER_LAYOUT[] = {
    FIELD(loop_member, instance), FIELD(loop_member, do_step), FIELD(loop_member, get), FIELD(loop_member, set),
    FIELD(loop_member, output_count), FIELD(loop_member, outputs), FIELD(loop_member, input_count),
    FIELD(loop_member, inputs), END(loop_member)};
static const loop_field_layout READER_LAYOUT[] = {
    FIELD(loop_reader, member), FIELD(loop_reader, read), FIELD(loop_reader, columns), END(loop_reader)};
static const loop_field_layout PLAN_LAYOUT[] = {
    FIELD(loop_plan, member_count), FIELD(loop_plan, members), FIELD(loop_plan, reader_count),
    FIELD(loop_plan, readers), FIELD(loop_plan, jacobi), FIELD(loop_plan, start), FIELD(loop_plan, step),
    FIELD(loop_plan, every), FIELD(loop_plan, time), FIELD(loop_plan, do_step_s), FIELD(loop_plan, exchange_s),
    END(loop_plan)};
static const loop_field_layout OUTCOME_LAYOUT[] = {
    FIELD(loop_outcome, steps), FIELD(loop_outcome, member), FIELD(loop_outcome, failed_in),
    FIELD(loop_outcome, status), END(loop_outcome)};

/* The layout of structure WHICH: 0 loop_values, 1 loop_feed, 2 loop_input, 3 loop_member,
 * 4 loop_reader, 5 loop_plan, 6 loop_outcome; NULL for any other. */
const loop_field_layout *hookload_loop_layout(int which)
{
    static const loop_field_layout *const LAYOUTS[] = {VALUES_LAYOUT, FEED_LAYOUT, INPUT_LAYOUT, MEMBER_LAYOUT,
                                                       READER_LAYOUT, PLAN_LAYOUT, OUTCOME_LAYOUT};
    return which >= 0 && which < (int)(sizeof LAYOUTS / sizeof *LAYOUTS) ? LAYOUTS[which] : NULL;
}

static double now_s(void)
{
    struct timespec clock;
    clock_gettime(CLOCK_MONOTONIC, &clock);
    return (double)clock.tv_sec + 1e-9 * (double)clock.tv_nsec;
}

/* START + k STEP, the product rounded before the sum. */
static double communication_point(double start, long k, double step)
{
    const double offset = (double)k * step;
    return start + offset;
}

static int get_values(const loop_member *member, loop_values *values)
{
    if (values->type == REAL) {
        return ((get_real_call)member->get[REAL])(member->instance, values->references, values->count,
                                                  values->values);
    }
    return ((get_integer_call)member->get[values->type])(member->instance, values->references, values->count,
                                                         values->values);
}

static int write_inputs(const loop_member *member)
{
    for (size_t i = 0; i < member->input_count; i++) {
        const loop_input *input = &member->inputs[i];
        const loop_values *target = &input->target;
        int status;
        if (target->type == REAL) {
            double *values = target->values;
            for (size_t j = 0; j < target->count; j++) {
                values[j] = ((const double *)input->feeds[j].source->values)[input->feeds[j].position];
            }
            status = ((set_real_call)member->set[REAL])(member->instance, target->references, target->count, values);
        } else {
            int *values = target->values;
            for (size_t j = 0; j < target->count; j++) {
                values[j] = ((const int *)input->feeds[j].source->values)[input->feeds[j].position];
            }
            status = ((set_integer_call)member->set[target->type])(member->instance, target->references,
                                                                   target->count, values);
        }
        if (status > FMI2_WARNING) {
            return status;
        }
    }
    return 0;
}

static int read_outputs(const loop_member *member)
{
    for (size_t i = 0; i < member->output_count; i++) {
        int status = get_values(member, &member->outputs[i]);
        if (status > FMI2_WARNING) {
            return status;
        }
    }
    return 0;
}

static int record(const loop_plan *plan, long row, int *member)
{
    for (size_t i = 0; i < plan->reader_count; i++) {
        const loop_reader *reader = &plan->readers[i];
        loop_values read = reader->read;
        int status = get_values(&plan->members[reader->member], &read);
        if (status > FMI2_WARNING) {
            *member = reader->member;
            return status;
        }
        for (size_t j = 0; j < read.count; j++) {
            reader->columns[j][row] = read.type == REAL ? ((const double *)read.values)[j]
                                                        : (double)((const int *)read.values)[j];
        }
    }
    return 0;
}

static int fail(loop_outcome *outcome, long k, int member, int failed_in, int status)
{
    outcome->steps = k;
    outcome->member = member;
    outcome->failed_in = failed_in;
    outcome->status = status;
    return 1;
}

/* Steps FIRST to FIRST + COUNT - 1 of the run; 0 when all are done, 1 when a call failed (see
 * OUTCOME). */
int hookload_step_loop(const loop_plan *plan, long first, long count, loop_outcome *outcome)
{
    const double h = plan->step;
    const int n = (int)plan->member_count;
    for (long k = first; k < first + count; k++) {
        const double current = communication_point(plan->start, k, h);
        if (plan->jacobi) {
            for (int i = 0; i < n; i++) {
                double before = now_s();
                int status = write_inputs(&plan->members[i]);
                plan->exchange_s[i] += now_s() - before;
                if (status) {
                    return fail(outcome, k, i, SETTING, status);
                }
            }
        }
        for (int i = 0; i < n; i++) {
            const loop_member *member = &plan->members[i];
            double before = now_s();
            int status = plan->jacobi ? 0 : write_inputs(member);
            if (status) {
                plan->exchange_s[i] += now_s() - before;
                return fail(outcome, k, i, SETTING, status);
            }
            double stepping = now_s();
            status = ((do_step_call)member->do_step)(member->instance, current, h, 1);
            double stepped = now_s();
            plan->do_step_s[i] += stepped - stepping;
            if (status > FMI2_WARNING) {
                plan->exchange_s[i] += stepping - before;
                return fail(outcome, k, i, STEPPING, status);
            }
            status = plan->jacobi ? 0 : read_outputs(member);
            plan->exchange_s[i] += stepping - before + now_s() - stepped;
            if (status) {
                return fail(outcome, k, i, GETTING, status);
            }
        }
        if (plan->jacobi) {
            for (int i = 0; i < n; i++) {
                double before = now_s();
                int status = read_outputs(&plan->members[i]);
                plan->exchange_s[i] += now_s() - before;
                if (status) {
                    return fail(outcome, k, i, GETTING, status);
                }
            }
        }
        if ((k + 1) % plan->every == 0) {
            long row = (k + 1) / plan->every;
            plan->time[row] = communication_point(plan->start, k + 1, h);
            int member = 0;
            int status = record(plan, row, &member);
            if (status) {
                return fail(outcome, k, member, RECORDING, status);
            }
        }
    }
    outcome->steps = first + count;
    outcome->failed_in = DONE;
    return 0;
}

// mj_step timing for `cargo xtask bench --vs mujoco`: the same loop as `time_per_call` in
// xtask/src/bench.rs — for each precomputed state k, set (qpos, qvel, qfrc_applied) and take
// one mj_step — calibrated the same way; prints JSON: ns per step for Euler and RK4.
//
// usage: mujoco_timing MODEL.xml STATES.txt REPS REP_SECONDS
#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

typedef struct {
  int count, n;
  double *q, *v, *a, *tau;
} States;

static int read_states(const char* path, States* s) {
  FILE* f = fopen(path, "r");
  if (!f) return 0;
  if (fscanf(f, "%d %d", &s->count, &s->n) != 2) return 0;
  size_t len = (size_t)s->count * (size_t)s->n;
  double** rows[4] = {&s->q, &s->v, &s->a, &s->tau};
  for (int r = 0; r < 4; r++) {
    *rows[r] = malloc(len * sizeof(double));
    for (size_t i = 0; i < len; i++)
      if (fscanf(f, "%lf", &(*rows[r])[i]) != 1) return 0;
  }
  fclose(f);
  return 1;
}

static double pass(const mjModel* m, mjData* d, const States* s, long outer) {
  double t0 = now();
  for (long o = 0; o < outer; o++) {
    for (int k = 0; k < s->count; k++) {
      const int n = s->n;
      for (int i = 0; i < n; i++) {
        d->qpos[i] = s->q[k * n + i];
        d->qvel[i] = s->v[k * n + i];
        d->qfrc_applied[i] = s->tau[k * n + i];
      }
      mj_step(m, d);
    }
  }
  return now() - t0;
}

static double time_per_step(const mjModel* m, mjData* d, const States* s, int reps, double rep_seconds) {
  long outer = 1;
  double dt;
  for (;;) {
    dt = pass(m, d, s, outer);
    if (dt >= 0.25 * rep_seconds || outer >= (1L << 40)) break;
    outer *= 2;
  }
  outer = (long)(outer * rep_seconds / (dt > 1e-9 ? dt : 1e-9) + 0.5);
  if (outer < 1) outer = 1;
  pass(m, d, s, outer);
  double best = 1e300;
  for (int r = 0; r < reps; r++) {
    double t = pass(m, d, s, outer) / ((double)outer * s->count);
    if (t < best) best = t;
  }
  return best * 1e9;
}

int main(int argc, char** argv) {
  if (argc != 5) {
    fprintf(stderr, "usage: %s MODEL.xml STATES.txt REPS REP_SECONDS\n", argv[0]);
    return 2;
  }
  char error[1000] = "";
  mjModel* m = mj_loadXML(argv[1], NULL, error, sizeof(error));
  if (!m) {
    fprintf(stderr, "cannot load %s: %s\n", argv[1], error);
    return 1;
  }
  States s;
  if (!read_states(argv[2], &s) || s.n != m->nv) {
    fprintf(stderr, "cannot read %s, or its dof differs from the model's nv = %d\n", argv[2], m->nv);
    return 1;
  }
  int reps = atoi(argv[3]);
  double rep_seconds = atof(argv[4]);
  mjData* d = mj_makeData(m);
  m->opt.timestep = 1e-5;
  m->opt.integrator = mjINT_EULER;
  double euler = time_per_step(m, d, &s, reps, rep_seconds);
  m->opt.integrator = mjINT_RK4;
  double rk4 = time_per_step(m, d, &s, reps, rep_seconds);
  printf("{\"mujoco_version\": \"%s\", \"nv\": %d, \"mj_step_euler_ns\": %.3f, \"mj_step_rk4_ns\": %.3f}\n",
         mj_versionString(), m->nv, euler, rk4);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}

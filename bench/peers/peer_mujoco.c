/* MuJoCo's side of the peer benchmark (issue 6): the `gen chain` planar chain
 * on hinge joints and the paper's rhombic linkage (three hinged rods, the loop
 * closed to the ground by a `connect` equality constraint), fixed-step
 * semi-implicit Euler or RK4.
 *
 *   peer_mujoco --case chain --n N | --case rhombic
 *               [--settings rk4_1e-3,euler_1e-4,...] [--reps R] [--ref X,Y] [--limit S]
 *               [--solref default|stiff] [--keep-xml FILE] [--star 0|1]
 *
 * Setting METHOD_DT: integrator (euler | rk4) and time step. Each body's frame
 * sits at its inboard pin, the mass centre at +L/2 on its x axis, 1 kg, inertia
 * (1e-4 m L², m L²/12, m L²/12) as `gen chain` writes it. Wall and CPU time of
 * the mj_step loop alone (XML compile excluded), medians over R repeats that go
 * round all settings; a setting whose first second of stepping extrapolates
 * past the limit is reported as status=over_limit with its estimate. One line per setting:
 *   peer=mujoco case=chain n=1000 setting=rk4_1e-3 wall_s=... cpu_s=... err=... steps=... reps=...
 * err is |tip − ref| at t = 1 s (chain) or max |θ − θ_exact| every 0.01 s
 * (rhombic). MuJoCo's constraints are soft: with --solref default the
 * loop closes with time constant 0.02 s; stiff sets solref = (2 dt, 1), the
 * stiffest MuJoCo accepts, and solimp = (0.99, 0.99, 0.001). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mujoco/mujoco.h>

#include "kanesim/exact.h"
#include "peer_util.h"

/* Write the chain of n rods as MJCF to f: bodies nested, one per rod, or with
 * star = 1 all n bodies children of the world (see chain_from_star). */
static void write_chain(FILE *f, long n, const char *integrator, double dt, int star) {
  fprintf(f, "<mujoco model=\"chain\">\n  <compiler inertiafromgeom=\"false\" angle=\"radian\"/>\n"
             "  <size njmax=\"10\" nconmax=\"10\"/>\n"
             "  <option timestep=\"%.17g\" gravity=\"0 -9.81 0\" integrator=\"%s\">"
             "<flag contact=\"disable\"/></option>\n  <worldbody>\n", dt, integrator);
  for (long k = 1; k <= n; k++)
    fprintf(f, "<body pos=\"%d 0 0\"><joint type=\"hinge\" axis=\"0 0 1\"/>"
               "<inertial pos=\"0.5 0 0\" mass=\"1\" diaginertia=\"1e-4 %.17g %.17g\"/>%s\n",
            k == 1 || star ? 0 : 1, 1.0 / 12, 1.0 / 12, star ? "</body>" : "");
  for (long k = 1; k <= n && !star; k++) fputs("</body>", f);
  fputs("\n  </worldbody>\n</mujoco>\n", f);
}

/* Write the rhombic linkage as MJCF to f: the rods placed at θ0 (hinge angles
 * measured from there), rod 3's far end connected to the ground at (0.5, 0). */
static void write_rhombic(FILE *f, const char *integrator, double dt, int stiff) {
  const double l = PEER_RH_L, th = PEER_RH_THETA0, I = l * l / 12, pi = acos(-1.0);
  const double a[3] = {-0.5 * pi + th, 0.5 * pi - th, 0.5 * pi + th}; /* relative rotations */
  char eq[160] = "";
  if (stiff) snprintf(eq, sizeof eq, " solref=\"%.17g 1\" solimp=\"0.99 0.99 0.001\"", 2 * dt);
  fprintf(f, "<mujoco model=\"rhombic\">\n  <compiler inertiafromgeom=\"false\" angle=\"radian\"/>\n"
             "  <option timestep=\"%.17g\" gravity=\"0 -9.81 0\" integrator=\"%s\">"
             "<flag contact=\"disable\"/></option>\n  <worldbody>\n", dt, integrator);
  for (int k = 0; k < 3; k++)
    fprintf(f, "<body name=\"rod%d\" pos=\"%.17g 0 0\" axisangle=\"0 0 1 %.17g\"><joint type=\"hinge\" "
               "axis=\"0 0 1\"/><inertial pos=\"%.17g 0 0\" mass=\"1\" diaginertia=\"%.17g %.17g %.17g\"/>\n",
            k + 1, k ? l : 0.0, a[k], 0.5 * l, 1e-4 * l * l, I, I);
  fputs("</body></body></body>\n  </worldbody>\n", f);
  fprintf(f, "  <equality><connect body1=\"rod3\" body2=\"world\" anchor=\"%.17g 0 0\"%s/></equality>\n</mujoco>\n",
          l, eq);
}

/* Turn the compiled star of n hinged bodies into the chain: MuJoCo 2.2.2's
 * XML parser (tinyxml2 9) refuses nesting deeper than 100 elements, so chains
 * past 96 bodies cannot be written as MJCF. The tree fields the compiler
 * derives from the nesting are rewritten here for a chain (parents, roots,
 * body offsets, subtree masses, dof parents, the sparse-inertia addresses and
 * sizes), then mj_setConst recomputes the qpos0-dependent constants. Checked
 * against the XML chain for n <= 96 (--star 1 forces this path). */
static void chain_from_star(mjModel *m) {
  int n = m->nv;
  m->nM = n * (n + 1) / 2;
  m->nD = n * n;
  m->body_subtreemass[0] = n;
  for (int b = 1; b <= n; b++) {
    m->body_parentid[b] = b - 1;
    m->body_rootid[b] = 1;
    m->body_pos[3 * b] = b == 1 ? 0 : 1;
    m->body_subtreemass[b] = n - b + 1;
  }
  for (int i = 0; i < n; i++) {
    m->dof_parentid[i] = i - 1;
    m->dof_Madr[i] = i * (i + 1) / 2;
  }
  m->stat.extent = n;
  mjData *d = mj_makeData(m);
  if (d) {
    mj_setConst(m, d);
    mj_deleteData(d);
  }
}

/* What one run measured. */
typedef struct {
  double wall, cpu, err, tip[2];
  long steps;
} run_result;

/* Compile the scene for one setting into *m (caller frees); 0 on success. */
static int build(int rhombic, long n, const char *method, double dt, int stiff, int star, const char *keep,
                 mjModel **m) {
  char path[] = "/tmp/peer_mujoco_XXXXXX";
  int fd = mkstemp(path);
  FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
  if (!f) return -1;
  const char *integ = !strcmp(method, "rk4") ? "RK4" : "Euler";
  if (rhombic) write_rhombic(f, integ, dt, stiff);
  else write_chain(f, n, integ, dt, star);
  fclose(f);
  char error[1000] = "";
  *m = mj_loadXML(path, NULL, error, sizeof error);
  if (keep) rename(path, keep);
  else remove(path);
  if (!*m) fprintf(stderr, "peer_mujoco: %s\n", error);
  if (*m && star) chain_from_star(*m);
  return *m ? 0 : -1;
}

/* World x, y of the point at body x = len of body b (its far end). */
static void tip_of(const mjModel *m, const mjData *d, int b, double len, double tip[2]) {
  const mjtNum *p = d->xpos + 3 * b, *R = d->xmat + 9 * b;
  tip[0] = p[0] + R[0] * len;
  tip[1] = p[1] + R[3] * len;
  (void)m;
}

/* One run to t = 1 s; stops early (returns 1) once the steps of the first
 * second of wall time predict more than limit s in all. */
static int run_once(const mjModel *m, int rhombic, double dt, double limit, run_result *out, double *estimate) {
  mjData *d = mj_makeData(m);
  if (!d) return -1;
  long nstep = lround(1.0 / dt), every = lround(0.01 / dt);
  const double omega = peer_rh_omega();
  double e = 0;
  mj_forward(m, d);
  double w0 = peer_wall(), c0 = peer_cpu();
  for (long s = 1; s <= nstep; s++) {
    mj_step(m, d);
    double el = peer_wall() - w0;
    if (el > 1.0 && s < nstep && (*estimate = el * (double)nstep / (double)s) > limit) {
      mj_deleteData(d);
      return 1;
    }
    if (rhombic && s % every == 0) {
      double th;
      ks_exact_pendulum(PEER_RH_THETA0, omega, (double)s * dt, &th, NULL, NULL);
      e = fmax(e, fabs(PEER_RH_THETA0 + d->qpos[0] - th));
    }
  }
  out->wall = peer_wall() - w0;
  out->cpu = peer_cpu() - c0;
  mj_kinematics(m, d);
  tip_of(m, d, m->nbody - 1, rhombic ? PEER_RH_L : 1.0, out->tip);
  out->err = e;
  out->steps = nstep;
  mj_deleteData(d);
  return 0;
}

int main(int argc, char **argv) {
  const char *cas = "chain", *keep = NULL;
  char settings_buf[1024] = "euler_1e-3,euler_1e-4,rk4_1e-3,rk4_1e-4";
  long n = 10;
  int reps = 5, have_ref = 0, stiff = 0, star = -1;
  double limit = 60, ref[2] = {0, 0};
  for (int i = 1; i + 1 < argc; i += 2) {
    const char *a = argv[i], *v = argv[i + 1];
    if (!strcmp(a, "--case")) cas = v;
    else if (!strcmp(a, "--n")) n = strtol(v, NULL, 10);
    else if (!strcmp(a, "--settings")) snprintf(settings_buf, sizeof settings_buf, "%s", v);
    else if (!strcmp(a, "--reps")) reps = atoi(v);
    else if (!strcmp(a, "--limit")) limit = atof(v);
    else if (!strcmp(a, "--solref")) stiff = !strcmp(v, "stiff");
    else if (!strcmp(a, "--keep-xml")) keep = v;
    else if (!strcmp(a, "--star")) star = atoi(v);
    else if (!strcmp(a, "--ref")) have_ref = sscanf(v, "%lf,%lf", &ref[0], &ref[1]) == 2;
    else {
      fprintf(stderr, "peer_mujoco: unknown option %s\n", a);
      return 2;
    }
  }
  int rhombic = !strcmp(cas, "rhombic");
  if (star < 0) star = !rhombic && n > 96;
  reps = reps < 1 ? 1 : reps > PEER_MAXREP ? PEER_MAXREP : reps;
  char *set[PEER_MAXSET];
  int nset = peer_split(settings_buf, set, PEER_MAXSET);
  mjModel *model[PEER_MAXSET] = {0};
  static double wall[PEER_MAXSET][PEER_MAXREP], cpu[PEER_MAXSET][PEER_MAXREP];
  run_result last[PEER_MAXSET];
  int done[PEER_MAXSET] = {0}, dead[PEER_MAXSET] = {0};
  char method[PEER_MAXSET][16];
  for (int k = 0; k < nset; k++) {
    sscanf(set[k], "%15[a-z0-9]", method[k]);
    if (build(rhombic, n, method[k], peer_setting_value(set[k]), stiff, star && !rhombic, keep, &model[k])) return 1;
  }
  const char *tag = rhombic ? (stiff ? "_stiff" : "_default") : "";
  for (int r = 0; r < reps; r++)
    for (int k = 0; k < nset; k++) {
      double est = 0;
      if (dead[k]) continue;
      int rc = run_once(model[k], rhombic, peer_setting_value(set[k]), limit, &last[k], &est);
      if (rc) {
        dead[k] = 1;
        printf("peer=mujoco case=%s n=%ld setting=%s%s status=%s est_wall_s=%.4g\n", cas, rhombic ? 3 : n,
               set[k], tag, rc > 0 ? "over_limit" : "failed", est);
        continue;
      }
      wall[k][done[k]] = last[k].wall;
      cpu[k][done[k]++] = last[k].cpu;
    }
  for (int k = 0; k < nset; k++) {
    if (!dead[k]) {
      run_result *x = &last[k];
      double e = rhombic ? x->err : have_ref ? hypot(x->tip[0] - ref[0], x->tip[1] - ref[1]) : NAN;
      printf("peer=mujoco case=%s n=%ld setting=%s%s wall_s=%.6g cpu_s=%.6g err=%.3e steps=%ld reps=%d "
             "tip_x=%.17g tip_y=%.17g\n",
             cas, rhombic ? 3 : n, set[k], tag, peer_median(wall[k], done[k]), peer_median(cpu[k], done[k]), e,
             x->steps, done[k], x->tip[0], x->tip[1]);
    }
    mj_deleteModel(model[k]);
  }
  return 0;
}

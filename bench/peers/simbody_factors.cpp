/* A copy of peer_simbody's chain run with one switch per difference from the
 * independent harness (simbody_plain.cpp), to measure each factor alone
 * (issue 16; results in bench/results/peers_harness.md). No kanesim code: build
 * it with plain g++ at any -O level, and with -DKS_LINK plus libkanesim.a /
 * libgomp to measure what linking kanesim into the Simbody program does.
 *
 *   simbody_factors [--n 1000] [--settings rkm_1.5e-4,...] [--reports 20] [--final 1]
 *                   [--init-timed 0] [--model 0] [--reps 1] [--rebuild 0]
 *
 * Defaults reproduce peer_simbody's timed region: setFinalTime(1), initialize
 * outside the clocks, 20 report intervals of 0.05 s each driven by
 * `while (getTime() < t) stepTo(t)`, a new integrator per run on one system.
 *   --reports K     K report intervals (1: a single stepTo(T) loop, as simbody_plain)
 *   --final 0|1     call setFinalTime(T) or not
 *   --init-timed 1  start the clocks before initialize (as simbody_plain)
 *   --model 1       realizeModel on the initial state before the runs
 *   --reps R        R rounds over the settings in this process; every run is printed
 *   --rebuild 1     build a new MultibodySystem for every run (cold system)
 * One line per run: sbf setting=... round=... wall_s=... cpu_s=... steps=... */
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <sys/resource.h>
#include <memory>
#include <string>
#include <vector>

#include "Simbody.h"
#ifdef KS_LINK
extern "C" {
#include "kanesim/exact.h"
}
#endif

using namespace SimTK;

namespace {

long minflt() {
  rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_minflt;
}

double now(clockid_t c) {
  timespec ts;
  clock_gettime(c, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Scene {
  MultibodySystem system;
  SimbodyMatterSubsystem matter{system};
  GeneralForceSubsystem forces{system};
  MobilizedBodyIndex last;
};

void build_chain(Scene &s, long n) {
  Force::UniformGravity(s.forces, s.matter, Vec3(0, -9.81, 0));
  Body::Rigid body(MassProperties(1.0, Vec3(0), Inertia(1e-4, 1.0 / 12, 1.0 / 12)));
  MobilizedBody parent = s.matter.Ground();
  for (long k = 1; k <= n; k++) {
    MobilizedBody::Pin pin(parent, Transform(Vec3(k == 1 ? 0.0 : 0.5, 0, 0)), body, Transform(Vec3(-0.5, 0, 0)));
    parent = pin;
  }
  s.last = parent.getMobilizedBodyIndex();
}

struct Opt {
  long n = 1000;
  int reports = 20, final_time = 1, init_timed = 0, model = 0, reps = 1, rebuild = 0;
};

void run_once(Scene &s, const State &initial, double acc, const Opt &o, double &wall, double &cpu, long &steps,
              double tip[2], long cnt[5]) {
  RungeKuttaMersonIntegrator integ(s.system);
  integ.setAccuracy(acc);
  if (o.final_time) integ.setFinalTime(1.0);
  double w0 = 0, c0 = 0;
  long f0 = 0;
  if (o.init_timed) w0 = now(CLOCK_MONOTONIC), c0 = now(CLOCK_PROCESS_CPUTIME_ID), f0 = minflt();
  integ.initialize(initial);
  if (!o.init_timed) w0 = now(CLOCK_MONOTONIC), c0 = now(CLOCK_PROCESS_CPUTIME_ID), f0 = minflt();
  for (int k = 1; k <= o.reports; k++) {
    double t = k == o.reports ? 1.0 : (double)k / o.reports;
    while (integ.getTime() < t) integ.stepTo(t);
    if (now(CLOCK_MONOTONIC) - w0 > 1e9) break; /* peer_simbody's limit check, kept for its cost */
  }
  wall = now(CLOCK_MONOTONIC) - w0;
  cpu = now(CLOCK_PROCESS_CPUTIME_ID) - c0;
  cnt[4] = minflt() - f0;
  const State &st = integ.getState();
  s.system.realize(st, Stage::Position);
  Vec3 p = s.matter.getMobilizedBody(s.last).findStationLocationInGround(st, Vec3(0.5, 0, 0));
  tip[0] = p[0];
  tip[1] = p[1];
  steps = integ.getNumStepsTaken();
  cnt[0] = integ.getNumStepsAttempted();
  cnt[1] = integ.getNumRealizations();
  cnt[2] = integ.getNumQProjections();
  cnt[3] = integ.getNumUProjections();
}

}  // namespace

int main(int argc, char **argv) {
  Opt o;
  char settings[1024] = "rkm_1.5e-4";
  for (int i = 1; i + 1 < argc; i += 2) {
    const char *a = argv[i], *v = argv[i + 1];
    if (!std::strcmp(a, "--n")) o.n = std::atol(v);
    else if (!std::strcmp(a, "--settings")) std::snprintf(settings, sizeof settings, "%s", v);
    else if (!std::strcmp(a, "--reports")) o.reports = std::atoi(v);
    else if (!std::strcmp(a, "--final")) o.final_time = std::atoi(v);
    else if (!std::strcmp(a, "--init-timed")) o.init_timed = std::atoi(v);
    else if (!std::strcmp(a, "--model")) o.model = std::atoi(v);
    else if (!std::strcmp(a, "--reps")) o.reps = std::atoi(v);
    else if (!std::strcmp(a, "--rebuild")) o.rebuild = std::atoi(v);
    else {
      std::fprintf(stderr, "simbody_factors: unknown option %s\n", a);
      return 2;
    }
  }
#ifdef KS_LINK
  double th; /* what peer_simbody uses kanesim for, so that the library is linked in */
  ks_exact_pendulum(0.3, 1.0, 0.0, &th, NULL, NULL);
#endif
  std::vector<std::string> set;
  for (char *t = std::strtok(settings, ","); t; t = std::strtok(NULL, ",")) set.push_back(t);
  std::unique_ptr<Scene> s(new Scene);
  build_chain(*s, o.n);
  State initial = s->system.realizeTopology();
  if (o.model) s->system.realizeModel(initial);
  for (int r = 0; r < o.reps; r++)
    for (const std::string &name : set) {
      if (o.rebuild && (r || &name != &set[0])) {
        s.reset(new Scene);
        build_chain(*s, o.n);
        initial = s->system.realizeTopology();
        if (o.model) s->system.realizeModel(initial);
      }
      double wall, cpu, tip[2];
      long steps, cnt[5];
      run_once(*s, initial, std::atof(name.c_str() + name.rfind('_') + 1), o, wall, cpu, steps, tip, cnt);
      std::printf("sbf n=%ld setting=%s round=%d reports=%d final=%d init_timed=%d model=%d rebuild=%d wall_s=%.6f "
                  "cpu_s=%.6f steps=%ld attempts=%ld realizations=%ld qproj=%ld uproj=%ld minflt=%ld tip_x=%.17g tip_y=%.17g\n",
                  o.n, name.c_str(), r, o.reports, o.final_time, o.init_timed, o.model, o.rebuild, wall, cpu, steps, cnt[0], cnt[1], cnt[2], cnt[3], cnt[4],
                  tip[0], tip[1]);
      std::fflush(stdout);
    }
  return 0;
}

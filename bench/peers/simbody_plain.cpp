/* The independent Simbody harness of issue 16: no kanesim code, built by hand
 * against Debian's Simbody 3.7 with plain g++ -O2:
 *
 *   g++ -O2 -I/usr/include/simbody bench/peers/simbody_plain.cpp -o simbody_plain \
 *       -lSimTKsimbody -lSimTKmath -lSimTKcommon
 *   simbody_plain N ACCURACY [T]
 *
 * A chain of N MobilizedBody::Pin, the 1 m / 1 kg rods of `kanesim gen chain`
 * (mass centre at mid-rod, centroidal inertia [1e-4, 1/12, 1/12], pins at body
 * x = -0.5 / +0.5, rod k on [k-1, k] of the x axis, at rest), gravity 9.81 m/s^2
 * along -y, RungeKuttaMersonIntegrator with setAccuracy(ACCURACY). Timed from
 * initialize through stepTo(T) (T = 1 s; called until getTime() reaches T): model building, realizeTopology
 * and output excluded. One run per process; prints one line
 *   plain n=N acc=A wall_s=... cpu_s=... steps=... attempts=... tip_x=... tip_y=...  */
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "Simbody.h"

using namespace SimTK;

static double now(clockid_t c) {
  timespec ts;
  clock_gettime(c, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: simbody_plain N ACCURACY [T]\n");
    return 2;
  }
  const int n = std::atoi(argv[1]);
  const double acc = std::atof(argv[2]), T = argc > 3 ? std::atof(argv[3]) : 1.0;

  MultibodySystem system;
  SimbodyMatterSubsystem matter(system);
  GeneralForceSubsystem forces(system);
  Force::UniformGravity(forces, matter, Vec3(0, -9.81, 0));
  Body::Rigid rod(MassProperties(1.0, Vec3(0), Inertia(1e-4, 1.0 / 12, 1.0 / 12)));
  MobilizedBody parent = matter.Ground();
  for (int k = 1; k <= n; k++)
    parent = MobilizedBody::Pin(parent, Transform(Vec3(k == 1 ? 0.0 : 0.5, 0, 0)), rod, Transform(Vec3(-0.5, 0, 0)));
  State state = system.realizeTopology();

  RungeKuttaMersonIntegrator integ(system);
  integ.setAccuracy(acc);
  const double w0 = now(CLOCK_MONOTONIC), c0 = now(CLOCK_PROCESS_CPUTIME_ID);
  integ.initialize(state);
  int calls = 0; /* the first stepTo after initialize returns at once (start of the continuous interval) */
  while (integ.getTime() < T) {
    integ.stepTo(T);
    calls++;
  }
  const double wall = now(CLOCK_MONOTONIC) - w0, cpu = now(CLOCK_PROCESS_CPUTIME_ID) - c0;

  const State &s = integ.getState();
  system.realize(s, Stage::Position);
  const Vec3 tip = parent.findStationLocationInGround(s, Vec3(0.5, 0, 0));
  std::printf("plain n=%d acc=%g t=%.17g wall_s=%.6f cpu_s=%.6f steps=%d attempts=%d stepto_calls=%d realizations=%d qproj=%d uproj=%d tip_x=%.17g tip_y=%.17g\n", n, acc,
              s.getTime(), wall, cpu, integ.getNumStepsTaken(), integ.getNumStepsAttempted(), calls, integ.getNumRealizations(), integ.getNumQProjections(), integ.getNumUProjections(), tip[0], tip[1]);
  return 0;
}

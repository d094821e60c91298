/* Simbody's side of the peer benchmark (issue 6): the `gen chain` planar chain
 * on MobilizedBody::Pin and the paper's rhombic linkage (three pins in a tree,
 * the fourth pin closed by two Constraint::PointInPlane rows, x and y), with
 * Simbody's error-controlled integrators.
 *
 *   peer_simbody --case chain --n N | --case rhombic
 *                [--settings rkm_1e-6,...] [--reps R] [--ref X,Y] [--limit S] [--reports K]
 *
 * Setting METHOD_ACC: rkm (RungeKuttaMerson), rkf (RungeKuttaFeldberg), rk3,
 * verlet, see2 (SemiExplicitEuler2), cpodes (CPodes BDF/Newton) at accuracy ACC
 * (constraint tolerance: Simbody's default, the accuracy). Each body's frame is
 * at its mass centre, pins at body x = ±L/2, 1 kg, inertia (1e-4 m L², m L²/12,
 * m L²/12) as `gen chain` writes it.
 *
 * Timing, Simbody at its best (issue 16, bench/results/peers_harness.md): wall
 * and CPU time of the stepTo calls alone — system building, realizeTopology,
 * setFinalTime(1) and initialize outside the clocks. The chain is driven by one
 * stepTo(1) (`--reports K`: K report intervals instead; every report time
 * costs Simbody an interpolated State, ~2 ms at N = 1000, half of it in page
 * faults of fresh State copies); the rhombic linkage needs its 101 report
 * times for its error. Medians over R repeats that go round all settings (a
 * new integrator each; in-process repeats measured no faster or slower with one
 * stepTo); a run past the limit stops and the setting is reported as
 * status=over_limit. One line per setting:
 *   peer=simbody case=chain n=1000 setting=rkm_1e-6 wall_s=... cpu_s=... err=... steps=... evals=... reps=...
 * err is |tip − ref| at t = 1 s (chain) or max |θ − θ_exact| every 0.01 s
 * (rhombic); evals = getNumRealizations (right-hand-side evaluations). */
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "Simbody.h"
extern "C" {
#include "kanesim/exact.h"
}
#include "peer_util.h"

using namespace SimTK;

namespace {

/* The multibody system of one case, built once. */
struct Scene {
  MultibodySystem system;
  SimbodyMatterSubsystem matter{system};
  GeneralForceSubsystem forces{system};
  MobilizedBodyIndex last, first; /* tip body; rod 1 (its pin is θ) */
  double half = 0.5;              /* half rod length */
  bool rhombic = false;
};

/* The chain of n rods of `gen chain`. */
void build_chain(Scene &s, long n) {
  Force::UniformGravity(s.forces, s.matter, Vec3(0, -9.81, 0));
  Body::Rigid body(MassProperties(1.0, Vec3(0), Inertia(1e-4, 1.0 / 12, 1.0 / 12)));
  MobilizedBody parent = s.matter.Ground();
  for (long k = 1; k <= n; k++) {
    MobilizedBody::Pin pin(parent, Transform(Vec3(k == 1 ? 0.0 : 0.5, 0, 0)), body, Transform(Vec3(-0.5, 0, 0)));
    if (k == 1) s.first = pin.getMobilizedBodyIndex();
    parent = pin;
  }
  s.last = parent.getMobilizedBodyIndex();
}

/* The rhombic linkage of apps/scenes/rhombic_linkage.json: pins 1-3 as a tree
 * with the scene's frames, pin 4 (rod 3's end to the ground at (0.5, 0)) as
 * two point-in-plane rows. */
void build_rhombic(Scene &s) {
  const double l = PEER_RH_L, h = 0.5 * l, I = l * l / 12;
  s.half = h;
  s.rhombic = true;
  Force::UniformGravity(s.forces, s.matter, Vec3(0, -9.81, 0));
  Body::Rigid body(MassProperties(1.0, Vec3(0), Inertia(1e-4 * l * l, I, I)));
  MobilizedBody::Pin p1(s.matter.Ground(), Transform(Rotation(-Pi / 2, ZAxis), Vec3(0)), body, Transform(Vec3(-h, 0, 0)));
  MobilizedBody::Pin p2(p1, Transform(Rotation(Pi / 2, ZAxis), Vec3(h, 0, 0)), body, Transform(Vec3(-h, 0, 0)));
  MobilizedBody::Pin p3(p2, Transform(Rotation(Pi / 2, ZAxis), Vec3(h, 0, 0)), body, Transform(Vec3(-h, 0, 0)));
  MobilizedBody ground = s.matter.Ground();
  Constraint::PointInPlane(ground, UnitVec3(1, 0, 0), l, p3, Vec3(h, 0, 0));
  Constraint::PointInPlane(ground, UnitVec3(0, 1, 0), 0.0, p3, Vec3(h, 0, 0));
  s.first = p1.getMobilizedBodyIndex();
  s.last = p3.getMobilizedBodyIndex();
}

/* A new integrator for a setting name, or null for an unknown method. */
std::unique_ptr<Integrator> make_integrator(const System &sys, const std::string &method) {
  if (method == "rkm") return std::unique_ptr<Integrator>(new RungeKuttaMersonIntegrator(sys));
  if (method == "rkf") return std::unique_ptr<Integrator>(new RungeKuttaFeldbergIntegrator(sys));
  if (method == "rk3") return std::unique_ptr<Integrator>(new RungeKutta3Integrator(sys));
  if (method == "verlet") return std::unique_ptr<Integrator>(new VerletIntegrator(sys));
  if (method == "see2") return std::unique_ptr<Integrator>(new SemiExplicitEuler2Integrator(sys));
  if (method == "cpodes") return std::unique_ptr<Integrator>(new CPodesIntegrator(sys, CPodes::BDF, CPodes::Newton));
  return nullptr;
}

/* What one run measured. */
struct RunResult {
  double wall = 0, cpu = 0, err = 0, tip[2] = {0, 0};
  long steps = 0, evals = 0;
  bool timeout = false;
};

/* One run to t = 1 s (the chain in `reports` report intervals, the rhombic
 * linkage through its 101 report times); stops after limit seconds. */
bool run_once(Scene &s, const State &initial, const std::string &method, double acc, double limit, int reports,
              RunResult &out) {
  std::unique_ptr<Integrator> integ = make_integrator(s.system, method);
  if (!integ) {
    std::fprintf(stderr, "peer_simbody: unknown method %s\n", method.c_str());
    return false;
  }
  integ->setAccuracy(acc);
  integ->setFinalTime(1.0);
  integ->initialize(initial);
  const double omega = peer_rh_omega();
  const int nout = s.rhombic ? PEER_RH_NOUT : reports + 1;
  double w0 = peer_wall(), c0 = peer_cpu(), e = 0;
  try {
    for (int k = 1; k < nout; k++) {
      double t = s.rhombic ? 0.01 * k : (double)k / reports;
      if (k == nout - 1) t = 1.0;
      while (integ->getTime() < t) integ->stepTo(t);
      if (s.rhombic) {
        double th;
        ks_exact_pendulum(PEER_RH_THETA0, omega, t, &th, NULL, NULL);
        const MobilizedBody::Pin &p1 = MobilizedBody::Pin::downcast(s.matter.getMobilizedBody(s.first));
        e = std::fmax(e, std::fabs(p1.getAngle(integ->getState()) - th));
      }
      if (peer_wall() - w0 > limit) {
        out.timeout = true;
        break;
      }
    }
  } catch (const std::exception &ex) {
    std::fprintf(stderr, "peer_simbody: %s at %g: %s\n", method.c_str(), acc, ex.what());
    return false;
  }
  out.wall = peer_wall() - w0;
  out.cpu = peer_cpu() - c0;
  const State &st = integ->getState();
  s.system.realize(st, Stage::Position);
  Vec3 tip = s.matter.getMobilizedBody(s.last).findStationLocationInGround(st, Vec3(s.half, 0, 0));
  out.tip[0] = tip[0];
  out.tip[1] = tip[1];
  out.err = e;
  out.steps = integ->getNumStepsTaken();
  out.evals = integ->getNumRealizations();
  return true;
}

}  // namespace

int main(int argc, char **argv) {
  std::string cas = "chain";
  char settings_buf[1024] = "rkm_1e-4,rkm_1e-6,rkm_1e-8";
  long n = 10;
  int reps = 5, have_ref = 0, reports = 1;
  double limit = 60, ref[2] = {0, 0};
  for (int i = 1; i + 1 < argc; i += 2) {
    const char *a = argv[i], *v = argv[i + 1];
    if (!std::strcmp(a, "--case")) cas = v;
    else if (!std::strcmp(a, "--n")) n = std::strtol(v, NULL, 10);
    else if (!std::strcmp(a, "--settings")) std::snprintf(settings_buf, sizeof settings_buf, "%s", v);
    else if (!std::strcmp(a, "--reps")) reps = std::atoi(v);
    else if (!std::strcmp(a, "--limit")) limit = std::atof(v);
    else if (!std::strcmp(a, "--reports")) reports = std::max(1, std::atoi(v));
    else if (!std::strcmp(a, "--ref")) have_ref = std::sscanf(v, "%lf,%lf", &ref[0], &ref[1]) == 2;
    else {
      std::fprintf(stderr, "peer_simbody: unknown option %s\n", a);
      return 2;
    }
  }
  const bool rhombic = cas == "rhombic";
  reps = reps < 1 ? 1 : reps > PEER_MAXREP ? PEER_MAXREP : reps;
  Scene s;
  if (rhombic) build_rhombic(s);
  else build_chain(s, n);
  State initial = s.system.realizeTopology();
  if (rhombic) {
    const double th = PEER_RH_THETA0;
    const double q[3] = {th, -th, th};
    for (int k = 0; k < 3; k++) s.matter.getMobilizedBody(MobilizedBodyIndex(k + 1)).setOneQ(initial, 0, q[k]);
    s.system.project(initial, 1e-14);
  }
  char *set[PEER_MAXSET];
  int nset = peer_split(settings_buf, set, PEER_MAXSET);
  static double wall[PEER_MAXSET][PEER_MAXREP], cpu[PEER_MAXSET][PEER_MAXREP];
  std::vector<RunResult> last(nset);
  std::vector<int> done(nset, 0), dead(nset, 0);
  const long nbody = rhombic ? 3 : n;
  for (int r = 0; r < reps; r++)
    for (int k = 0; k < nset; k++) {
      if (dead[k]) continue;
      char method[16] = "";
      std::sscanf(set[k], "%15[a-z0-9]", method);
      if (!run_once(s, initial, method, peer_setting_value(set[k]), limit, reports, last[k]) || last[k].timeout) {
        dead[k] = 1;
        std::printf("peer=simbody case=%s n=%ld setting=%s status=%s wall_s=%.4g steps=%ld\n", cas.c_str(), nbody,
                    set[k], last[k].timeout ? "over_limit" : "failed", last[k].wall, last[k].steps);
        std::fflush(stdout);
        continue;
      }
      wall[k][done[k]] = last[k].wall;
      cpu[k][done[k]++] = last[k].cpu;
    }
  for (int k = 0; k < nset; k++) {
    if (dead[k]) continue;
    const RunResult &x = last[k];
    double e = rhombic ? x.err : have_ref ? std::hypot(x.tip[0] - ref[0], x.tip[1] - ref[1]) : NAN;
    std::printf("peer=simbody case=%s n=%ld setting=%s wall_s=%.6g cpu_s=%.6g err=%.3e steps=%ld evals=%ld reps=%d "
                "tip_x=%.17g tip_y=%.17g\n",
                cas.c_str(), nbody, set[k], peer_median(wall[k], done[k]), peer_median(cpu[k], done[k]), e, x.steps, x.evals,
                done[k], x.tip[0], x.tip[1]);
  }
  return 0;
}

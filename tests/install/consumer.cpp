// The C++ twin of consumer.c (tests/install.cmake): the same run through the
// C API from C++ (the headers' extern "C"), with RAII owners and a std::vector
// row, printing the named columns of the last row as NAME=VALUE (%.17g).
//   consumer_cxx SCENE T_END DT COLUMN...
#include <kanesim/model.h>
#include <kanesim/scene.h>
#include <kanesim/sim.h>
#include <kanesim/version.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct SceneFree { void operator()(ks_scene *s) const { ks_scene_free(&s); } };
struct ModelFree { void operator()(ks_model *m) const { ks_model_free(&m); } };
struct SimFree { void operator()(ks_sim *s) const { ks_sim_free(&s); } };

// Throw the library's message on a failed call.
void check(int rc, const ks_error &err) {
  if (rc) throw std::runtime_error(err.text);
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s SCENE T_END DT COLUMN...\n", argv[0]);
    return 2;
  }
  if (std::string(ks_version()) != KANESIM_VERSION_STRING) {
    std::fprintf(stderr, "library %s, headers %s\n", ks_version(), KANESIM_VERSION_STRING);
    return 1;
  }
  try {
    const double t_end = std::atof(argv[2]), dt = std::atof(argv[3]);
    ks_error err{};
    ks_scene *s = nullptr;
    check(ks_scene_load_file(argv[1], &s, &err), err);
    std::unique_ptr<ks_scene, SceneFree> scene(s);
    ks_model *m = nullptr;
    check(ks_model_compile(scene.get(), &m, &err), err);
    std::unique_ptr<ks_model, ModelFree> model(m);
    ks_sim_options o;
    ks_sim_options_default(&o);
    o.reactions = 1;
    o.t_stop = t_end;
    ks_sim *si = nullptr;
    check(ks_sim_create(model.get(), &o, &si, &err), err);
    std::unique_ptr<ks_sim, SimFree> sim(si);
    std::vector<double> row(static_cast<size_t>(ks_sim_ncolumns(sim.get())));
    for (long k = 0;; k++) {  // the CLI's output times: k dt below t_end, then t_end
      const double t = k * dt < t_end * (1 - 1e-12) ? k * dt : t_end;
      if (k > 0) check(ks_sim_advance(sim.get(), t, &err), err);
      check(ks_sim_output_row(sim.get(), row.data(), &err), err);
      if (t == t_end) break;
    }
    for (int a = 4; a < argc; a++) {
      size_t i = 0;
      while (i < row.size() && std::string(ks_sim_column_name(sim.get(), static_cast<int>(i))) != argv[a]) i++;
      if (i == row.size()) throw std::runtime_error(std::string("no column '") + argv[a] + "'");
      std::printf("%s=%.17g\n", argv[a], row[i]);
    }
  } catch (const std::exception &e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}

/* The structure report of a model (`kanesim check`'s lines), also under a
 * simulation's options (Python's Sim.check()), public. */
#include <stdio.h>

#include "kanesim/sim.h"

/* Write the report's key=value lines to f. */
int ks_model_report(const ks_model *m, FILE *f) { return ks_model_report_options(m, NULL, f); }

/* The report of a simulation of m with options o (NULL: the defaults). */
int ks_model_report_options(const ks_model *m, const ks_sim_options *o, FILE *f) {
  fprintf(f, "bodies=%d\n", m->nbody);
  fprintf(f, "joints=%d\n", m->njoint);
  fprintf(f, "coordinates=%d\n", m->nv);
  fprintf(f, "constraints=%d\n", m->nrow);
  fprintf(f, "redundant=%d\n", m->nrow - m->nrow_active);
  fprintf(f, "dof=%d\n", m->ndof);
  fprintf(f, "loop_blocks=%d\n", m->nblock);
  int closures = 0;
  for (int j = 0; j < m->njoint; j++) closures += !m->joint_in_tree[j];
  fprintf(f, "loop_closures=%d\n", closures);
  char why[512], auto_why[512];
  int form = o ? o->formulation : KS_FORMULATION_AUTO;
  if (form == KS_FORMULATION_AUTO) form = ks_formulation_choose(m, why, sizeof why);
  else snprintf(why, sizeof why, "chosen in the options (auto would pick %s)",
                ks_formulation_name(ks_formulation_choose(m, auto_why, sizeof auto_why)));
  fprintf(f, "formulation=%s\nformulation_reason=%s\n", ks_formulation_name(form), why);
  int integ = o ? o->integrator : KS_INTEGRATOR_AUTO;
  if (integ == KS_INTEGRATOR_AUTO) integ = ks_integrator_choose(m, o, why, sizeof why); /* o NULL: the defaults */
  else snprintf(why, sizeof why, "chosen in the options (auto would pick %s)",
                ks_integrator_name(ks_integrator_choose(m, o, auto_why, sizeof auto_why)));
  fprintf(f, "integrator=%s\nintegrator_reason=%s\n", ks_integrator_name(integ), why);
  if (o) fprintf(f, "threads=%d\nrtol=%.17g\natol=%.17g\n", o->threads, o->rtol, o->atol);
  int planar = ks_model_planar(m, why, sizeof why);
  fprintf(f, "planar=%d\n", planar);
  if (!planar) fprintf(f, "planar_reason=%s\n", why);
  const ks_adjustment *adj[2] = {&m->assembly_q, &m->assembly_u};
  for (int k = 0; k < 2; k++) {
    if (adj[k]->joint < 0) continue;
    char name[160];
    ks_adjustment_coord_name(m, adj[k], k, name, sizeof name);
    fprintf(f, "assembly_%c=%.6g\nassembly_%c_unit=%s\nassembly_%c_at=%s\n", "qu"[k], adj[k]->amount, "qu"[k],
            adj[k]->unit, "qu"[k], name);
  }
  for (int r = 0; r < m->nrow; r++)
    if (m->row_active[r] < 0)
      fprintf(f, "redundant_row=%s.%s\n", m->scene->joints[m->row_joint[r]].name, ks_comp_name(m->row_comp[r]));
  return fflush(f) != 0 || ferror(f) ? KS_ERR_IO : 0;
}

/* The simulation object shared by sim.c (the facade over the engines) and output.c (rows). */
#ifndef KANESIM_SIM_INTERNAL_H
#define KANESIM_SIM_INTERNAL_H

#include "integrate/engine.h"
#include "integrate/erk_driver.h"
#include "integrate/ida_driver.h"
#include "kanesim/sim.h"
#include "model/maximal.h"
#include "model/output_frame.h"

struct ks_sim {
  const ks_model *m;
  ks_sim_options opt;
  ks_maximal eng;       /* the model's maximal equations: the 3-D engine's, and energies and loads of every path */
  ks_engine engine;     /* the engine in use (engine.h): maximal, planar or joint */
  ks_ida_driver *drv;   /* its integrator: IDA (bdf), or NULL */
  ks_erk_driver *erk;   /* or ERKStep (erk; the joint path only) */
  int integrator;       /* the integrator in use (ks_integrator) */
  double *yout;         /* (engine's ny) the integrator's state at t, the engine's layout */
  const double *q, *v;  /* (nq), (nv) the state at t in maximal coordinates (the engine's) */
  double t;             /* time of the output state */
  int formulation;      /* the formulation in use */
  /* output */
  int ncol;
  char **colname;       /* (ncol) */
  ks_output_columns cols;  /* the optional column groups of a row */
  ks_output_frame frame;/* the output quantities of the current row */
};

/* Build the output column names and the frame. */
int ks_sim_columns_init(ks_sim *s);

/* The output row (ks_sim's columns for model m, loads when reactions) of frame f. */
void ks_output_frame_row(const ks_model *m, const ks_output_columns *cols, const ks_output_frame *f, double *row);

#endif

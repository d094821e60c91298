/* The simulation object shared by sim.c (IDA driver) and output.c (rows). */
#ifndef KANESIM_SIM_INTERNAL_H
#define KANESIM_SIM_INTERNAL_H

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "joint_engine.h"
#include "kanesim/sim.h"
#include "maximal.h"
#include "newton_matrix.h"
#include "newton_test.h"
#include "ordering.h"
#include "planar_engine.h"
#include "rank_monitor.h"

struct ks_sim {
  const ks_model *m;
  ks_joint_engine *je;  /* the joint-coordinate engine when it runs this simulation, else NULL */
  ks_planar_engine *pe; /* the planar engine (maximal path of a planar scene), else NULL */
  double *jq, *jv;      /* (nq), (nv) the state of je or pe in maximal coordinates */
  ks_sim_options opt;
  ks_maximal eng;
  ks_newton_matrix nm;
  ks_rank_monitor rm;
  ks_matrix_order nm_order;   /* the Newton matrix's order for KLU (outlives the first setup) */
  ks_ordering_choice nm_choice;
  SUNContext ctx;
  void *ida;
  N_Vector yy, yp, yout, work;
  SUNMatrix J;
  SUNLinearSolver LS;
  ks_newton_test newton; /* IDA's Newton iteration with our convergence test */
  double t;             /* time of the state in yout */
  double t_ida;         /* IDA's internal time */
  ks_sim_stats st;
  long base[7];         /* IDA counters accumulated before the last IDAReInit */
  double *atol;         /* (ny) absolute tolerances of the error weights (set_tolerances) */
  double h_lam;         /* steps below it scale the multipliers' weights by h / h_lam (error_weights_cb) */
  int rank_pending;     /* the last step passed the output time: its rank check waits for the next step */
  double lam_relax;     /* factor on the multipliers' atol, raised when Newton stalls */
  double floor_k;       /* attainable-accuracy floor in units of eps x scale (0: none; raised after lam_relax) */
  N_Vector floor;       /* (ny) the floor added to every 1/weight, or NULL */
  char ida_msg[KS_ERROR_TEXT]; /* IDA's last error message */
  /* output */
  int ncol;
  char **colname;       /* (ncol) */
  double *qprev;        /* (njoint x 7) last coordinates, for continuous angles */
  double *vdot, *lambda;/* (nv), (nrow_active) */
  double *lam_full;     /* (nrow) */
};

/* Build the output column names. */
int ks_sim_columns_init(ks_sim *s);

#endif

#include <stdio.h>
#include "nspfem.h"

int main(void) {
  double xy[] = {0, 0, 1, 0, 0, 1, 1, 1}, u[8]; /* 4 nodes (m), x0 y0 x1 y1 ... */
  size_t nodes[] = {0, 1, 2, 3}, bottom[] = {0, 1}, group;
  const char *names[] = {"YoungModulus", "PoissonRatio"};
  const double values[] = {1e7, 0.3}; /* Pa, - */
  nspfem_model *m = NULL;
  nspfem_behaviour *b = NULL;
  if (nspfem_model_new(xy, 4, 1.0, NSPFEM_DEFAULT_ALPHA, &m) ||
      nspfem_behaviour_builtin("elastic", &b) ||
      nspfem_model_add_material(m, "block", b, 2000.0, nodes, 4, names, values, 2, &group) ||
      nspfem_model_prescribe_velocity(m, bottom, 2, 1, 0.0) ||
      nspfem_model_set_gravity(m, 0.0, -9.81) ||
      nspfem_model_advance_to(m, 0.01, NULL) ||
      nspfem_model_get_displacements(m, u, 8)) {
    fprintf(stderr, "nspfem: %s\n", nspfem_last_error());
    return 1;
  }
  printf("top-left node moved down by %g m\n", -u[5]);
  nspfem_behaviour_free(b);
  nspfem_model_free(m);
  return 0;
}

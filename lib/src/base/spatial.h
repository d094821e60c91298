/* Small dense 3-D math: vectors, 3x3 matrices (row-major), unit quaternions
 * [w x y z]. Output first, sizes in the prototypes (as MuJoCo's util_spatial). */
#ifndef KANESIM_SPATIAL_H
#define KANESIM_SPATIAL_H

#define KS_PI 3.14159265358979323846

/* r = a + b */
void ks_vec3_add(double r[3], const double a[3], const double b[3]);
/* r = a - b */
void ks_vec3_sub(double r[3], const double a[3], const double b[3]);
/* r = s * a */
void ks_vec3_scale(double r[3], const double a[3], double s);
/* r += s * a */
void ks_vec3_addscl(double r[3], const double a[3], double s);
/* a . b */
double ks_vec3_dot(const double a[3], const double b[3]);
/* |a| */
double ks_vec3_norm(const double a[3]);
/* r = a x b (r may alias neither a nor b) */
void ks_vec3_cross(double r[3], const double a[3], const double b[3]);

/* r = M a */
void ks_mat3_mulvec(double r[3], const double M[9], const double a[3]);
/* r = Mᵀ a */
void ks_mat3_tmulvec(double r[3], const double M[9], const double a[3]);
/* C = A B */
void ks_mat3_mul(double C[9], const double A[9], const double B[9]);
/* C = Aᵀ B */
void ks_mat3_tmul(double C[9], const double A[9], const double B[9]);
/* C = A Bᵀ (C may alias neither A nor B) */
static inline void ks_mat3_mult(double C[9], const double A[9], const double B[9]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      C[3 * i + j] = A[3 * i] * B[3 * j] + A[3 * i + 1] * B[3 * j + 1] + A[3 * i + 2] * B[3 * j + 2];
}

/* r = a ⊗ b (Hamilton product) */
void ks_quat_mul(double r[4], const double a[4], const double b[4]);
/* r = conj(a) */
void ks_quat_conj(double r[4], const double a[4]);
/* Normalise q in place; returns its norm before. */
double ks_quat_normalize(double q[4]);
/* R (row-major) of the rotation of q/|q| (body -> world for a body quaternion). */
void ks_quat_to_mat(double R[9], const double q[4]);
/* Unit quaternion of a rotation matrix (w >= 0). */
void ks_mat_to_quat(double q[4], const double R[9]);
/* q of a rotation by angle about a unit axis. */
void ks_quat_from_axis_angle(double q[4], const double axis[3], double angle);
/* r = rotation of v by q/|q| */
void ks_quat_rotate(double r[3], const double q[4], const double v[3]);
/* G(q) (3x4, row-major): body angular velocity w = 2 G(q) qdot, qdot = ½ Gᵀ w for unit q. */
void ks_quat_gmat(double G[12], const double q[4]);

#endif

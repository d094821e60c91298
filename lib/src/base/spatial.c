/* Small dense 3-D math: vectors, 3x3 matrices, quaternions. */
#include "base/spatial.h"

#include <math.h>

/* r = a + b */
void ks_vec3_add(double r[3], const double a[3], const double b[3]) {
  r[0] = a[0] + b[0]; r[1] = a[1] + b[1]; r[2] = a[2] + b[2];
}

/* r = a - b */
void ks_vec3_sub(double r[3], const double a[3], const double b[3]) {
  r[0] = a[0] - b[0]; r[1] = a[1] - b[1]; r[2] = a[2] - b[2];
}

/* r = s * a */
void ks_vec3_scale(double r[3], const double a[3], double s) {
  r[0] = s * a[0]; r[1] = s * a[1]; r[2] = s * a[2];
}

/* r += s * a */
void ks_vec3_addscl(double r[3], const double a[3], double s) {
  r[0] += s * a[0]; r[1] += s * a[1]; r[2] += s * a[2];
}

/* a . b */
double ks_vec3_dot(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* |a| */
double ks_vec3_norm(const double a[3]) { return sqrt(ks_vec3_dot(a, a)); }

/* r = a x b */
void ks_vec3_cross(double r[3], const double a[3], const double b[3]) {
  r[0] = a[1] * b[2] - a[2] * b[1];
  r[1] = a[2] * b[0] - a[0] * b[2];
  r[2] = a[0] * b[1] - a[1] * b[0];
}

/* r = M a */
void ks_mat3_mulvec(double r[3], const double M[9], const double a[3]) {
  double t0 = M[0] * a[0] + M[1] * a[1] + M[2] * a[2];
  double t1 = M[3] * a[0] + M[4] * a[1] + M[5] * a[2];
  double t2 = M[6] * a[0] + M[7] * a[1] + M[8] * a[2];
  r[0] = t0; r[1] = t1; r[2] = t2;
}

/* r = Mᵀ a */
void ks_mat3_tmulvec(double r[3], const double M[9], const double a[3]) {
  double t0 = M[0] * a[0] + M[3] * a[1] + M[6] * a[2];
  double t1 = M[1] * a[0] + M[4] * a[1] + M[7] * a[2];
  double t2 = M[2] * a[0] + M[5] * a[1] + M[8] * a[2];
  r[0] = t0; r[1] = t1; r[2] = t2;
}

/* C = A B */
void ks_mat3_mul(double C[9], const double A[9], const double B[9]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

/* C = Aᵀ B */
void ks_mat3_tmul(double C[9], const double A[9], const double B[9]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      C[3 * i + j] = A[i] * B[j] + A[3 + i] * B[3 + j] + A[6 + i] * B[6 + j];
}

/* r = a ⊗ b (Hamilton product) */
void ks_quat_mul(double r[4], const double a[4], const double b[4]) {
  double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  r[0] = w; r[1] = x; r[2] = y; r[3] = z;
}

/* r = conj(a) */
void ks_quat_conj(double r[4], const double a[4]) {
  r[0] = a[0]; r[1] = -a[1]; r[2] = -a[2]; r[3] = -a[3];
}

/* Normalise q in place; returns its norm before. */
double ks_quat_normalize(double q[4]) {
  double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (n > 0) for (int i = 0; i < 4; i++) q[i] /= n;
  return n;
}

/* R (row-major) of the rotation of q/|q|. */
void ks_quat_to_mat(double R[9], const double q[4]) {
  double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  double s = n2 > 0 ? 2.0 / n2 : 0.0;
  double w = q[0], x = q[1], y = q[2], z = q[3];
  R[0] = 1 - s * (y * y + z * z); R[1] = s * (x * y - w * z);     R[2] = s * (x * z + w * y);
  R[3] = s * (x * y + w * z);     R[4] = 1 - s * (x * x + z * z); R[5] = s * (y * z - w * x);
  R[6] = s * (x * z - w * y);     R[7] = s * (y * z + w * x);     R[8] = 1 - s * (x * x + y * y);
}

/* Unit quaternion of a rotation matrix (w >= 0), Shepperd's method. */
void ks_mat_to_quat(double q[4], const double R[9]) {
  double tr = R[0] + R[4] + R[8];
  if (tr > 0) {
    double s = sqrt(tr + 1.0) * 2;
    q[0] = 0.25 * s; q[1] = (R[7] - R[5]) / s; q[2] = (R[2] - R[6]) / s; q[3] = (R[3] - R[1]) / s;
  } else if (R[0] > R[4] && R[0] > R[8]) {
    double s = sqrt(1.0 + R[0] - R[4] - R[8]) * 2;
    q[0] = (R[7] - R[5]) / s; q[1] = 0.25 * s; q[2] = (R[1] + R[3]) / s; q[3] = (R[2] + R[6]) / s;
  } else if (R[4] > R[8]) {
    double s = sqrt(1.0 + R[4] - R[0] - R[8]) * 2;
    q[0] = (R[2] - R[6]) / s; q[1] = (R[1] + R[3]) / s; q[2] = 0.25 * s; q[3] = (R[5] + R[7]) / s;
  } else {
    double s = sqrt(1.0 + R[8] - R[0] - R[4]) * 2;
    q[0] = (R[3] - R[1]) / s; q[1] = (R[2] + R[6]) / s; q[2] = (R[5] + R[7]) / s; q[3] = 0.25 * s;
  }
  if (q[0] < 0) for (int i = 0; i < 4; i++) q[i] = -q[i];
  ks_quat_normalize(q);
}

/* q of a rotation by angle about a unit axis. */
void ks_quat_from_axis_angle(double q[4], const double axis[3], double angle) {
  double s = sin(0.5 * angle);
  q[0] = cos(0.5 * angle); q[1] = s * axis[0]; q[2] = s * axis[1]; q[3] = s * axis[2];
}

/* r = rotation of v by q/|q| */
void ks_quat_rotate(double r[3], const double q[4], const double v[3]) {
  double R[9];
  ks_quat_to_mat(R, q);
  ks_mat3_mulvec(r, R, v);
}

/* G(q) (3x4 row-major) with body angular velocity w = 2 G(q) qdot. */
void ks_quat_gmat(double G[12], const double q[4]) {
  double w = q[0], x = q[1], y = q[2], z = q[3];
  G[0] = -x; G[1] = w;  G[2] = z;   G[3] = -y;
  G[4] = -y; G[5] = -z; G[6] = w;   G[7] = x;
  G[8] = -z; G[9] = y;  G[10] = -x; G[11] = w;
}

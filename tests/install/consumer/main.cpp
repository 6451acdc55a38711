// A separate project using the installed sharpmesh package.
#include <sharpmesh/kernels/predicates.hpp>

#include <cstdio>

int main() {
  const double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {0, 1, 0}, d[3] = {0, 0, 1};
  const auto s = sharpmesh::orient3d(a, b, c, d);
  std::printf("orient3d = %d\n", static_cast<int>(s));
  return s == sharpmesh::Sign::zero ? 1 : 0;
}

// Cortex-M smoke image: the FPU, static constructors and Eigen fixed-size math work on the
// emulated MCU. Built with CELLA_SMOKE_FAIL it fails on purpose (one false check), so the
// suite proves that a failure on the MCU fails `make test`.
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "cella/geometry.hpp"
#include "cella/static_vector.hpp"
#include "mcu_check.hpp"

namespace {

volatile int g_seed = 127;  // read at run time, so the constructor below cannot be folded away

struct StaticInit {
  int magic;
  StaticInit() : magic(g_seed) {}
};
StaticInit g_static_init;

}  // namespace

int main() {
  using cella::Vec3;
  cella::board::uart_init();
  cella::board::uart_write("cella smoke on " CELLA_MCU_NAME "\r\n");

  MCU_CHECK(g_static_init.magic == 127);

  const Vec3 z = Vec3(1.0f, 0.0f, 0.0f).cross(Vec3(0.0f, 1.0f, 0.0f));
  MCU_CHECK(z == Vec3(0.0f, 0.0f, 1.0f));

  Eigen::Matrix3f m;
  m << 4.0f, 1.0f, 0.5f, 1.0f, 3.0f, 0.25f, 0.5f, 0.25f, 2.0f;
  MCU_CHECK((m.inverse() * m).isApprox(Eigen::Matrix3f::Identity(), 1e-5f));

  const float d = cella::distance_to_segment(Vec3(5.0f, 3.0f, 4.0f), Vec3::Zero(), Vec3(10.0f, 0.0f, 0.0f));
  MCU_CHECK(d == 5.0f);
  MCU_CHECK(cella::distance_to_segment(Vec3(0.0f, 3.0f, 4.0f), Vec3::Zero(), Vec3::Zero()) == 5.0f);

  cella::StaticVector<int, 2> v;
  MCU_CHECK(v.push_back(1) && v.push_back(2) && !v.push_back(3));

#if defined(CELLA_SMOKE_FAIL) || defined(CELLA_FAIL_ON_PURPOSE)
  MCU_CHECK(1 + 1 == 3);  // deliberately false
#endif
  return cella::mcu_test::finish("smoke");
}

// sensors.hpp: the counter-based noise and one pipeline tick, against values computed
// independently (splitmix64's published outputs; Python integers and floats for the normals;
// the filter, bias, delay and rate of a short run worked by hand).
#include <cstdint>
#include <vector>

#include "check.hpp"
#include "sensors.hpp"

using fj_sensors::normal;
using fj_sensors::Pipeline;
using fj_sensors::splitmix;

static void test_splitmix() {
  // the first two outputs of splitmix64 seeded with 0 (its reference implementation)
  CHECK(splitmix(0) == 0xE220A8397B1DCDAFULL);
  CHECK(splitmix(0x9E3779B97F4A7C15ULL) == 0x6E789E6AA1B965F4ULL);
  CHECK(splitmix(12345) == 0x22118258A9D111A0ULL);
}

static void test_normal() {
  // Box-Muller of the (seed, tick, lane) hashes, computed with Python's exact integers and
  // binary64 floats (flexjoint.sensors.noise is the reference): the same bits
  CHECK_BITS(normal(0, 0, 0), 0.7966432461629371);
  CHECK_BITS(normal(7, 3, 2), 1.1608745106529081);
  CHECK_BITS(normal(9223372036854775813ULL, 1000, 11), -1.1363162023343913);
  // lanes and ticks draw different samples
  CHECK(normal(7, 3, 2) != normal(7, 3, 3));
  CHECK(normal(7, 3, 2) != normal(7, 4, 2));
}

static void test_pipeline_by_hand() {
  // lane 0: filter pole a = 0.5, bias 0.25, delay 1 tick; lane 1: the rate of lane 0
  // (rate pole 0), period T = 0.5 s
  Pipeline p(1, 0.5, {0.0, 0.0}, {0.25, 0.0}, {0.0, 0.0}, {0.5, 0.0}, {1, 0}, {-1, 0},
             {0.0, 0.0});
  CHECK(p.size() == 2);
  double y[2];
  const double z0[2] = {1.0, 0.0}, z1[2] = {3.0, 0.0}, z2[2] = {3.0, 0.0};
  p.step(0, z0, y);  // f = 1, s = 1.25; the ring starts settled at s_0
  CHECK_BITS(y[0], 1.25);
  CHECK_BITS(y[1], 0.0);  // r_0 = 0
  p.step(1, z1, y);  // f = 0.5 * 1 + 0.5 * 3 = 2, s = 2.25; reads s_0
  CHECK_BITS(y[0], 1.25);
  CHECK_BITS(y[1], 0.0);
  p.step(2, z2, y);  // f = 2.5, s = 2.75; reads s_1 = 2.25; rate (2.25 - 1.25) / 0.5
  CHECK_BITS(y[0], 2.25);
  CHECK_BITS(y[1], 2.0);
  // the state carries a run on: a second pipeline set to it gives the same next reading
  Pipeline q(1, 0.5, {0.0, 0.0}, {0.25, 0.0}, {0.0, 0.0}, {0.5, 0.0}, {1, 0}, {-1, 0},
             {0.0, 0.0});
  q.set_state(p.state());
  double yp[2], yq[2];
  p.step(3, z2, yp);
  q.step(3, z2, yq);
  CHECK_BITS(yp[0], yq[0]);
  CHECK_BITS(yp[1], yq[1]);
  CHECK_BITS(yp[0], 2.75);
}

static void test_quantisation_and_noise() {
  // step 0.5: round half to even of s / d; noise sigma adds sigma N(seed, tick, lane)
  Pipeline p(7, 0.1, {0.0, 2.0}, {0.0, 0.0}, {0.5, 0.0}, {0.0, 0.0}, {0, 0}, {-1, -1},
             {0.0, 0.0});
  double y[2];
  const double z[2] = {0.75, 1.0};  // 0.75 / 0.5 = 1.5 -> 2 (even) -> 1.0
  p.step(3, z, y);
  CHECK_BITS(y[0], 1.0);
  CHECK_BITS(y[1], 1.0 + 2.0 * normal(7, 3, 1));
}

static void test_bad_lanes() {
  CHECK_THROWS(Pipeline(0, 0.1, {0.0}, {0.0, 0.0}, {0.0}, {0.0}, {0}, {-1}, {0.0}),
               std::invalid_argument);
  CHECK_THROWS(Pipeline(0, 0.1, {0.0}, {0.0}, {0.0}, {0.0}, {-1}, {-1}, {0.0}),
               std::invalid_argument);
  // a rate lane must read a measured lane
  CHECK_THROWS(Pipeline(0, 0.1, {0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}, {0, 0}, {1, 0},
                        {0.0, 0.0}),
               std::invalid_argument);
  Pipeline p(0, 0.1, {0.0}, {0.0}, {0.0}, {0.0}, {0}, {-1}, {0.0});
  CHECK_THROWS(p.set_state(std::vector<double>(2, 0.0)), std::invalid_argument);
}

int main() {
  test_splitmix();
  test_normal();
  test_pipeline_by_hand();
  test_quantisation_and_noise();
  test_bad_lanes();
  return fj_test::finish("test_sensors");
}

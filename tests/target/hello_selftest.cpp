// Demo image for the MCU port: checks the instruction-count calibration, times a plain loop,
// Eigen's 8x8 float matrix-vector product (default and lazyProduct) and LDLT factor + solve,
// checks their results, and reports the stack high-water mark. Ends with "selftest: PASS" (exit 0) or "selftest: FAIL" (exit 1).

#include "wheelload/hal/mcu/cycle_counter.hpp"
#include "wheelload/hal/mcu/semihost.hpp"
#include "wheelload/hal/mcu/stack_usage.hpp"
#include "wheelload/hal/mcu/text.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cstdint>

namespace {

namespace mcu = wheelload::hal::mcu;

using Matrix8f = Eigen::Matrix<float, 8, 8>;
using Vector8f = Eigen::Matrix<float, 8, 1>;

// Repetitions per measurement: enough that the 40-instruction tick quantum is below 0.01
// instructions per call, few enough to stay far from the 2^24-tick wrap.
constexpr std::uint32_t kRepetitions = 10000;

bool g_ok = true;

void check(bool condition, const char* what) {
  if (!condition) {
    g_ok = false;
    mcu::semihost::write("check failed: ");
    mcu::semihost::write(what);
    mcu::semihost::write("\n");
  }
}

void report(const char* name, std::uint32_t instructions) {
  mcu::TextBuffer line;
  line.append(name).append(" instructions_per_step: ").append_uint(instructions).append('\n');
  mcu::semihost::write(line.c_str());
}

float abs_f(float v) { return v < 0.0f ? -v : v; }

// A fixed-length integer loop whose body the optimiser cannot fold away (volatile source).
struct SumLoop {
  volatile std::int32_t source[16] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
  std::int32_t sum = 0;
  void operator()() {
    std::int32_t s = 0;
    for (const volatile std::int32_t& v : source) {
      s += v;
    }
    sum = s;
  }
};

struct MatVec {
  Matrix8f A;
  Vector8f x;
  Vector8f y;
  void operator()() { y.noalias() = A * x; }
};

// The same product evaluated coefficient by coefficient (no GEMV kernel call, fully unrolled).
struct LazyMatVec {
  Matrix8f A;
  Vector8f x;
  Vector8f y;
  void operator()() { y.noalias() = A.lazyProduct(x); }
};

struct LdltSolve {
  Matrix8f A;
  Vector8f b;
  Vector8f x;
  Eigen::LDLT<Matrix8f> ldlt;
  void operator()() {
    ldlt.compute(A);
    x = ldlt.solve(b);
  }
};

// Static storage: the measured objects stay off the (measured) stack.
SumLoop g_sum_loop;
MatVec g_mat_vec;
LazyMatVec g_lazy_mat_vec;
LdltSolve g_ldlt;

}  // namespace

int main() {
  mcu::semihost::write("hello_selftest on " WHEELLOAD_QEMU_MACHINE_NAME "\n");

  // GIVEN the board's SysTick under -icount shift=0
  const std::uint32_t per_tick = mcu::calibrate_instructions_per_tick();
  {
    mcu::TextBuffer line;
    line.append("calibration: ").append_uint(per_tick).append(" instructions per SysTick tick\n");
    mcu::semihost::write(line.c_str());
  }
  check(per_tick == WHEELLOAD_EXPECTED_INSTRUCTIONS_PER_TICK,
        "instructions per tick differs from the board's expected ratio (is -icount shift=0 set?)");

  // WHEN a 16-element volatile sum runs
  const std::uint32_t loop_instructions = mcu::instructions_per_call(g_sum_loop, kRepetitions, per_tick);
  report("sum_loop_16", loop_instructions);
  // THEN the result is right and the count is plausible (16 loads + 16 adds at the very least)
  check(g_sum_loop.sum == 136, "sum_loop_16 result");
  check(loop_instructions >= 32 && loop_instructions < 200, "sum_loop_16 instruction count");

  // WHEN y = A x runs for a matrix with A(i, j) = i + j / 8 and x(j) = j
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) {
      g_mat_vec.A(i, j) = static_cast<float>(i) + static_cast<float>(j) / 8.0f;
    }
    g_mat_vec.x(i) = static_cast<float>(i);
  }
#ifndef WHEELLOAD_UNOPTIMISED_BUILD
  const std::uint32_t matvec_instructions = mcu::instructions_per_call(g_mat_vec, kRepetitions, per_tick);
  report("matvec_8x8_f32", matvec_instructions);
  // THEN y(i) = i * sum(j) + sum(j^2) / 8 = 28 i + 17.5
  for (int i = 0; i < 8; ++i) {
    check(abs_f(g_mat_vec.y(i) - (28.0f * static_cast<float>(i) + 17.5f)) < 1e-4f, "matvec_8x8_f32 result");
  }
  check(matvec_instructions > 64, "matvec_8x8_f32 instruction count");
#else
  // Eigen's default A * x goes through its GEMV kernel, whose temporary-buffer macro keeps a
  // malloc fallback that only the optimiser removes; the heap guard refuses it at -Og/-O0.
  mcu::semihost::write("matvec_8x8_f32: skipped in Debug builds (GEMV keeps a heap fallback)\n");
#endif

  g_lazy_mat_vec.A = g_mat_vec.A;
  g_lazy_mat_vec.x = g_mat_vec.x;
  const std::uint32_t lazy_instructions = mcu::instructions_per_call(g_lazy_mat_vec, kRepetitions, per_tick);
  report("matvec_8x8_f32_lazy", lazy_instructions);
  for (int i = 0; i < 8; ++i) {
    check(abs_f(g_lazy_mat_vec.y(i) - (28.0f * static_cast<float>(i) + 17.5f)) < 1e-4f,
          "matvec_8x8_f32_lazy result");
  }

  // WHEN an LDLT factor + solve runs on a symmetric positive definite A = M^T M + 8 I
  Matrix8f m;
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) {
      m(i, j) = static_cast<float>((i * 7 + j * 3) % 5) - 2.0f;
    }
    g_ldlt.b(i) = static_cast<float>(i + 1);
  }
  // lazyProduct here and below: outside the measured code, so keep it buildable at -Og too.
  g_ldlt.A = m.transpose().lazyProduct(m) + 8.0f * Matrix8f::Identity();
  const std::uint32_t ldlt_instructions = mcu::instructions_per_call(g_ldlt, 1000, per_tick);
  report("ldlt_8x8_f32", ldlt_instructions);
  // THEN A x reproduces b
  const float residual = (g_ldlt.A.lazyProduct(g_ldlt.x) - g_ldlt.b).cwiseAbs().maxCoeff();
  {
    mcu::TextBuffer line;
    line.append("ldlt_8x8_f32 residual: ").append_fixed(residual, 7).append('\n');
    mcu::semihost::write(line.c_str());
  }
  check(residual < 1e-4f, "ldlt_8x8_f32 residual");

  const std::size_t stack_used = mcu::stack_used_bytes();
  {
    mcu::TextBuffer line;
    line.append("stack_used_bytes: ").append_uint(stack_used).append(" of ").append_uint(mcu::stack_size_bytes()).append('\n');
    mcu::semihost::write(line.c_str());
  }
  check(!mcu::stack_overflowed(), "stack overflow");
  // Zero would mean main ran on some other stack: crt0 moved SP and _stack_init did not bring
  // it back into mps2.ld's region (see startup_cortex_m.cpp).
  check(stack_used > 0, "main does not run on the painted stack region");

  mcu::semihost::write(g_ok ? "selftest: PASS\n" : "selftest: FAIL\n");
  return g_ok ? mcu::semihost::kStatusSuccess : mcu::semihost::kStatusFailure;
}

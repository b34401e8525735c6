// The integer timeline: time as a 64-bit tick count over [time_begin, time_end], with
// power-of-two time bins (a particle in bin b steps by 2^b ticks), as in GADGET and SWIFT.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace kestrel {

using IntegerTime = std::int64_t;
// 32 bits, not 8: the force gather reads its neighbours' bins in vector lanes, and GCC 12
// cannot vectorise a gather of 1-byte values.
using TimeBin = std::int32_t;

inline constexpr int max_time_bin = 56;  // the whole run is one step of the largest bin
inline constexpr IntegerTime max_integer_time = IntegerTime{1} << max_time_bin;

// Ticks in one step of bin b.
constexpr IntegerTime ticks_of_bin(int bin) { return IntegerTime{1} << bin; }

// The largest bin whose step fits at time ti, i.e. the number of trailing zeros of ti (a
// particle may enter bin b only at a multiple of 2^b). ti = 0 fits every bin.
constexpr int largest_bin_allowed_at(IntegerTime ti) {
  return ti == 0 ? max_time_bin : std::countr_zero(static_cast<std::uint64_t>(ti));
}

// The end of the step of bin b that contains ti (ti is a multiple of 2^b for an active
// particle, so this is ti + 2^b then).
constexpr IntegerTime step_end(IntegerTime ti, int bin) {
  return ((ti >> bin) + 1) << bin;
}

// The start of the step of bin b that contains ti.
constexpr IntegerTime step_start(IntegerTime ti, int bin) { return (ti >> bin) << bin; }

// Maps integer to physical time and back, over [time_begin, time_end].
class Timeline {
 public:
  constexpr Timeline(double time_begin, double time_end)
      : begin_(time_begin), end_(time_end),
        base_((time_end - time_begin) / static_cast<double>(max_integer_time)) {}

  constexpr double time_begin() const { return begin_; }
  constexpr double time_end() const { return end_; }
  constexpr double time_base() const { return base_; }  // physical time of one tick

  constexpr double physical_time(IntegerTime ti) const {
    return ti == max_integer_time ? end_ : begin_ + static_cast<double>(ti) * base_;
  }
  constexpr double step_duration(int bin) const {
    return static_cast<double>(ticks_of_bin(bin)) * base_;
  }
  // The last tick at or before physical time t (clamped to the run).
  IntegerTime integer_time_before(double t) const {
    if (t <= begin_) return 0;
    if (t >= end_) return max_integer_time;
    const double ticks = std::floor((t - begin_) / base_);
    return static_cast<IntegerTime>(ticks);
  }
  // The largest bin whose step does not exceed dt (bin 0 if dt is below one tick); -1 when dt
  // is not positive.
  int bin_for_time_step(double dt) const {
    if (!(dt > 0.0)) return -1;
    const double ticks = dt / base_;
    if (ticks >= static_cast<double>(max_integer_time)) return max_time_bin;
    if (ticks < 1.0) return 0;
    int bin = std::ilogb(ticks);  // floor(log2(ticks)) for ticks >= 1
    if (bin > max_time_bin) bin = max_time_bin;
    return bin;
  }

 private:
  double begin_, end_, base_;
};

}  // namespace kestrel

// A test for non-finite doubles by their bits, for loops that must stay vectorised (solver_impl.hpp,
// kkt_system.cpp). Not a public header.
#pragma once

#include <cstdint>
#include <cstring>

namespace cv {
namespace globalopt {
namespace conic {
namespace detail {

/// Bit 63 of the result is set iff v is not finite (exponent all ones: ±inf or NaN): the exponent
/// field plus one in its lowest bit carries into the sign bit only then. Integer operations, so
/// that a loop which ORs it up over a vector vectorises.
inline std::uint64_t nonFiniteBit(double v) {
    constexpr std::uint64_t kExponent = 0x7ff0000000000000ULL, kExponentOne = 0x0010000000000000ULL;
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    return (bits & kExponent) + kExponentOne;
}
inline bool anyNonFinite(std::uint64_t orOfNonFiniteBits) { return orOfNonFiniteBits >> 63; }

}  // namespace detail
}  // namespace conic
}  // namespace globalopt
}  // namespace cv

// FmmForces for multipole order 5 (see gravity_forces_impl.hpp).
#include "tasks/gravity_forces_impl.hpp"

namespace kestrel::gravity_detail {
template std::unique_ptr<GravityForces> make_fmm_forces<5>(const GravityForceSettings&);
}  // namespace kestrel::gravity_detail

// FmmForces for multipole orders 1, 2, 3, 4 (see gravity_forces_impl.hpp).
#include "tasks/gravity_forces_impl.hpp"

namespace kestrel::gravity_detail {
template std::unique_ptr<GravityForces> make_fmm_forces<1>(const GravityForceSettings&);
template std::unique_ptr<GravityForces> make_fmm_forces<2>(const GravityForceSettings&);
template std::unique_ptr<GravityForces> make_fmm_forces<3>(const GravityForceSettings&);
template std::unique_ptr<GravityForces> make_fmm_forces<4>(const GravityForceSettings&);
}  // namespace kestrel::gravity_detail

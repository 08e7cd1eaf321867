// Explicit instantiations of SE3 and SO3xR3 for double and liedyn::Jet4.
#include "liedyn/lie/se3.hpp"

#include "liedyn/lie/concept.hpp"
#include "liedyn/lie/so3xr3.hpp"

namespace liedyn {

template class SE3<double>;
template class SE3<Jet4>;
template class SO3xR3<double>;
template class SO3xR3<Jet4>;

static_assert(LieGroup<SE3<double>>);
static_assert(LieGroup<SO3xR3<double>>);
static_assert(LieGroup<SE3<Jet4>>);
static_assert(LieGroup<SO3xR3<Jet4>>);

}  // namespace liedyn

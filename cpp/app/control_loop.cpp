#include "app/control_loop.hpp"

namespace quadctl {

template class TickLoop<LowLevel>;

}  // namespace quadctl

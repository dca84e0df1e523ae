#include "tasknet/comm/comm.hpp"

namespace tasknet::comm {

const char* library_name() { return "tasknet_comm"; }

}  // namespace tasknet::comm

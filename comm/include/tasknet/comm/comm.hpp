#pragma once
// The communication library over Fast DDS: participants, topics, QoS, communication actions and
// fault injection. Filled in by the DDS communication work; the target exists so the layering
// (comm → idl, analysis) is in place.

namespace tasknet::comm {

const char* library_name();

}  // namespace tasknet::comm

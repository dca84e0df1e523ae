#pragma once
// DDS Security (the builtin plugins of the OMG DDS Security specification): PKI authentication,
// access control with signed governance and permissions documents, AES-GCM encryption. Files are
// made by scripts/make-certs.

#include <string>

namespace tasknet::comm {

struct SecurityConfig {
  bool enabled = false;
  std::string identity_ca;           // CA certificate that signed the team's identities (PEM)
  std::string identity_certificate;  // this participant's certificate (PEM)
  std::string private_key;           // this participant's key (PEM)
  std::string permissions_ca;        // CA certificate that signed governance and permissions
  std::string governance;            // signed governance document (S/MIME)
  std::string permissions;           // signed permissions of this participant (S/MIME)
};

}  // namespace tasknet::comm

#pragma once

namespace dyra {
// "MAJOR.MINOR.PATCH+gitrev", recorded in every output file.
const char* version();
}  // namespace dyra

#pragma once
// What build this is; generated at every build by cmake/BuildInfo.cmake.
namespace sphfdem::build_info {
const char* git_revision();
const char* compiler();
const char* build_type();
const char* flags();
const char* version();
}  // namespace sphfdem::build_info

#pragma once
// What archdem-build does once its command line is read: description (TOML) -> case file (HDF5),
// with a report of the model's size and its rounding length on stdout.
#include <string>

namespace archdem::build {

// Builds the case of the description at `description_path` and writes it to `case_path`. Returns
// the exit status: 0, or 1 with the error on stderr (nothing written).
int build_case_file(const std::string& description_path, const std::string& case_path);

}  // namespace archdem::build

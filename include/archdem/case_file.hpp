#pragma once
// The case file (HDF5): the one input of archdem-mpi. Layout in docs/case-format.md.
#include <string>

#include "archdem/case.hpp"

namespace archdem {

constexpr int kCaseFormatVersion = 2;  // 2: /params@zone_formulation

// Writes atomically (to a temporary name, then rename): a failed write leaves no partial file.
void write_case(const CaseSpec& c, const std::string& path);

// Reads and validates; throws InputError naming the dataset and what is wrong.
CaseSpec read_case(const std::string& path);

// Validates a case in memory (the same checks read_case applies); throws InputError.
void validate_case(const CaseSpec& c);

}  // namespace archdem

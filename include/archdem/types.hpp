#pragma once
// Basic types shared by every part of archdem. SI units throughout: m, s, kg, N, Pa.
// 2D plane strain: forces are per metre of out-of-plane width (N/m) unless a name says otherwise.
#include <cstdint>
#include <string>
#include <stdexcept>

namespace archdem {

using Index = std::int32_t;   // local index into a structure-of-arrays container
using GlobalId = std::int64_t; // id stable across ranks, files and restarts

// Raised for any invalid input (case file, description, parameters); the message names the place.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Raised when a run cannot go on (instability, NaN, energy blow-up); the message names step and gridpoint.
struct RunError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Fixity bits of a gridpoint degree of freedom.
enum Fixity : std::uint8_t { kFree = 0, kFixX = 1, kFixY = 2, kFixXY = 3 };

// What a block is; decides the interface kind between two blocks.
enum class BlockKind : std::uint8_t { Voussoir = 0, Fill = 1, Cell = 2, Platen = 3, Abutment = 4, Base = 5, Generic = 6 };

// The four interface kinds of the paper (section 2.2) plus a generic one for verification problems.
enum class InterfaceKind : std::uint8_t { Mortar = 0, RingBackfill = 1, BackfillBackfill = 2, PlatenBackfill = 3, Generic = 4 };

}  // namespace archdem

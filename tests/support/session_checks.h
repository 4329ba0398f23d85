// Checks of a stored session shared by the whole-session tests (tests/e2e): what "no frame lost,
// duplicated or paired with the wrong stop" means on disk. gtest assertions; call from a test.
#ifndef CIB_TESTS_SUPPORT_SESSION_CHECKS_H
#define CIB_TESTS_SUPPORT_SESSION_CHECKS_H

#include <string>

#include "station/units.h"

namespace cib::testing {

// One usable frame per stop at the stop's commanded position (within a microstep), alpha within one
// microstep of the commanded angle, no file recorded twice, `expected_stops` stops with a frame.
void CheckFrames(const std::string& dir, int expected_stops = 60, const station::Drive& drive = station::Drive());

// The frame stored for a stop shows that stop: it correlates better with a fresh render (default
// scene) at the stop's angle than with renders at the neighbouring stops' angles (8 stops checked).
void CheckImagesShowTheirStops(const std::string& dir, const station::Drive& drive = station::Drive());

// Non-empty lines of a file (frames.jsonl as a session writes it).
int CountLines(const std::string& path);

}  // namespace cib::testing

#endif

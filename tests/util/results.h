// Comparing two Results in tests: one definition of "the same answer".
#pragma once

#include <string>

#include "manipcd/collision/checker.h"

namespace manipcd::test {

/// "colliding (link,obstacle,other_link) ..., N contacts" for failure messages.
std::string describe(const Result& r);

/// Exact equality of everything but the test count: the verdict, the pairs in order and every
/// contact field by field (points, normals and depths compared as doubles, bit for bit).
/// Failures are gtest failures naming `where`.
void expectSameResult(const Result& a, const Result& b, const std::string& where);

}  // namespace manipcd::test

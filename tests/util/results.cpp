#include "util/results.h"

#include <gtest/gtest.h>

namespace manipcd::test {

std::string describe(const Result& r) {
  std::string s = r.colliding ? "colliding" : "free";
  for (const PairHit& p : r.pairs)
    s += " (" + std::to_string(p.link) + "," + std::to_string(p.obstacle) + "," +
         std::to_string(p.other_link) + ")";
  return s + ", " + std::to_string(r.contacts.size()) + " contacts";
}

namespace {
// ASSERT_* returns from the function it is in: the checks live here so that a size mismatch
// stops before indexing.
void compare(const Result& a, const Result& b, const std::string& where) {
  ASSERT_EQ(a.colliding, b.colliding) << where << ": " << describe(a) << " vs " << describe(b);
  ASSERT_EQ(a.pairs.size(), b.pairs.size()) << where << ": " << describe(a) << " vs " << describe(b);
  for (std::size_t i = 0; i < a.pairs.size(); ++i) {
    EXPECT_EQ(a.pairs[i].link, b.pairs[i].link) << where << ", pair " << i;
    EXPECT_EQ(a.pairs[i].obstacle, b.pairs[i].obstacle) << where << ", pair " << i;
    EXPECT_EQ(a.pairs[i].other_link, b.pairs[i].other_link) << where << ", pair " << i;
  }
  ASSERT_EQ(a.contacts.size(), b.contacts.size()) << where << ": " << describe(a) << " vs " << describe(b);
  for (std::size_t i = 0; i < a.contacts.size(); ++i) {
    const Contact &x = a.contacts[i], &y = b.contacts[i];
    ASSERT_TRUE(x.link == y.link && x.obstacle == y.obstacle && x.other_link == y.other_link &&
                x.point == y.point && x.p_W == y.p_W && x.normal_W == y.normal_W && x.depth == y.depth)
        << where << ": contact " << i << " differs (link " << x.link << "/" << y.link << ", point "
        << x.point << "/" << y.point << ", depth " << x.depth << "/" << y.depth << ")";
  }
}
}  // namespace

void expectSameResult(const Result& a, const Result& b, const std::string& where) {
  compare(a, b, where);
}

}  // namespace manipcd::test

// Labels shown in several large parts on both surfaces are matched part to part by their neighbourhoods
// (register/label_parts.hpp), whichever part is larger on which surface.
#include <gtest/gtest.h>

#include <set>

#include "gcmap/register/label_parts.hpp"
#include "test_support.hpp"

using namespace gcmap;

namespace {

// A 20x20 grid: label 1 in two blobs, the left one inside label 3, the right one inside label 4 (left half 3,
// right half 4). The blobs' widths are given, so either may be the larger.
Labels two_blobs(const Mesh& m, int n, int left_width, int right_width) {
  Labels l;
  l.ids.resize(m.num_vertices());
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      int id = j <= n / 2 ? 3 : 4;
      if (i >= 8 && i <= 12 && j >= 2 && j < 2 + left_width) id = 1;
      if (i >= 8 && i <= 12 && j <= n - 2 && j > n - 2 - right_width) id = 1;
      l.ids[i * (n + 1) + j] = id;
    }
  l.table.entries = {make_label_entry(1, "X"), make_label_entry(3, "left"), make_label_entry(4, "right")};
  return l;
}

std::set<std::string> names_at(const Labels& l, const std::vector<int>& vertices) {
  std::set<std::string> out;
  for (int v : vertices) out.insert(l.table.name_of(l.ids[v]));
  return out;
}

}  // namespace

TEST(LabelParts, PartsAreMatchedByNeighboursNotBySize) {
  const int n = 20;
  const Mesh m = test::planar_grid(n);
  const Labels a = two_blobs(m, n, 6, 3);  // source: the left part is the larger
  const Labels b = two_blobs(m, n, 3, 6);  // target: the right part is the larger
  const LabelParts p = split_shared_label_parts(m, a, m, b);
  ASSERT_EQ(p.split.size(), 1u);
  EXPECT_EQ(p.split[0].name, "X");
  EXPECT_EQ(p.split[0].parts, 2);
  EXPECT_GT(p.split[0].similarity, 0.9);
  // The centre of each blob carries one name, and the same name on both surfaces.
  const int left = 10 * (n + 1) + 3, right = 10 * (n + 1) + (n - 3);
  EXPECT_EQ(names_at(p.source, {left}), names_at(p.target, {left}));
  EXPECT_EQ(names_at(p.source, {right}), names_at(p.target, {right}));
  EXPECT_NE(names_at(p.source, {left}), names_at(p.source, {right}));
  // The source's larger part keeps the name; the other is "X (part 2)".
  EXPECT_EQ(p.source.table.name_of(p.source.ids[left]), "X");
  EXPECT_EQ(p.source.table.name_of(p.source.ids[right]), "X (part 2)");
  // The inputs are copied, not changed: X is one label there.
  EXPECT_EQ(a.ids[right], 1);
  EXPECT_EQ(b.ids[left], 1);
}

TEST(LabelParts, ALabelInOnePartOnBothSurfacesIsLeftAlone) {
  const int n = 20;
  const Mesh m = test::planar_grid(n);
  const Labels a = two_blobs(m, n, 6, 3);
  const Labels one = two_blobs(m, n, 6, 0), other = two_blobs(m, n, 5, 0);  // X in one part (left) on both
  const LabelParts p = split_shared_label_parts(m, one, m, other);
  EXPECT_TRUE(p.split.empty());
  EXPECT_TRUE(p.kept.empty());
  EXPECT_EQ(p.source.ids, one.ids);
  EXPECT_EQ(p.target.ids, other.ids);
  // A small second piece (below min_share) is not a part either.
  LabelPartOptions o;
  o.min_share = 0.4;
  const Labels small = two_blobs(m, n, 8, 2);  // 10 of 50 vertices
  EXPECT_TRUE(split_shared_label_parts(m, small, m, small, o).split.empty());
  EXPECT_EQ(split_shared_label_parts(m, small, m, small).split.size(), 1u);  // 0.2 of the label: a part
  // Ignored labels are never split.
  o = {};
  o.ignore = {"X"};
  EXPECT_TRUE(split_shared_label_parts(m, a, m, a, o).split.empty());
}

TEST(LabelParts, OnOneSurfaceOnlyThePartLikeTheOtherSurfacesRegionIsKept) {
  const int n = 20;
  const Mesh m = test::planar_grid(n);
  const Labels a = two_blobs(m, n, 6, 3);  // source: X in two parts, the larger inside "left"
  const Labels b = two_blobs(m, n, 0, 4);  // target: X in one part, inside "right"
  const LabelParts p = split_shared_label_parts(m, a, m, b);
  EXPECT_TRUE(p.split.empty());
  ASSERT_EQ(p.kept.size(), 1u);
  EXPECT_EQ(p.kept[0].name, "X");
  EXPECT_EQ(p.kept[0].side, "source");
  EXPECT_GT(p.kept[0].similarity, p.kept[0].largest_similarity);
  const int left = 10 * (n + 1) + 3, right = 10 * (n + 1) + (n - 3);
  EXPECT_EQ(p.source.table.name_of(p.source.ids[right]), "X");    // the part like the target's X stays
  EXPECT_EQ(p.source.table.name_of(p.source.ids[left]), "left");  // the larger goes to its neighbour
  EXPECT_EQ(p.target.ids, b.ids);
  // When the larger part is the one like the other surface's region, it is kept and the smaller goes (decided
  // here, not left to preparation, whose choice goes by face area).
  const Labels b_left = two_blobs(m, n, 4, 0);
  const LabelParts q = split_shared_label_parts(m, a, m, b_left);
  ASSERT_EQ(q.kept.size(), 1u);
  EXPECT_EQ(q.kept[0].similarity, q.kept[0].largest_similarity);
  EXPECT_EQ(q.source.table.name_of(q.source.ids[left]), "X");
  EXPECT_EQ(q.source.table.name_of(q.source.ids[right]), "right");
}

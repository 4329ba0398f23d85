// Restrict(): the project of some of its blocks.
#include <gtest/gtest.h>

#include "project/project.h"

namespace cib::project {
namespace {

const char* kTwoBlocks = R"({
  "format": "cib-project/1",
  "camera": {"width": 1280, "height": 1024, "c": 1400.0},
  "blocks": [
    {"id": "I", "radius": 0.5, "images": [{"id": "I-00", "alpha": 0.0}, {"id": "I-01", "alpha": 12.0}]},
    {"id": "II", "phi": 180.0, "radius": 0.5, "images": [{"id": "II-00", "alpha": 0.0}, {"id": "II-01", "alpha": 12.0}]}
  ],
  "points": [{"id": "A", "X": 3, "Y": 0, "Z": -6}, {"id": "B", "X": -3, "Y": 0, "Z": 6},
             {"id": "C", "X": 0, "Y": 1, "Z": 5, "sigma": 0.01}],
  "observations": [{"image": "I-00", "point": "A", "u": 1, "v": 2}, {"image": "I-01", "point": "A", "u": 3, "v": 4},
                   {"image": "II-00", "point": "B", "u": 5, "v": 6}, {"image": "II-01", "point": "B", "u": 7, "v": 8},
                   {"image": "I-01", "point": "D", "u": 9, "v": 10}, {"image": "II-01", "point": "D", "u": 1, "v": 1}],
  "distances": [{"from": "A", "to": "D", "d": 1.0}, {"from": "A", "to": "B", "d": 2.0}]
})";

TEST(Restrict, KeepsTheBlocksTheirObservationsPointsAndDistances) {
  const Project p = ParseProject(kTwoBlocks);
  const Project r = Restrict(p, {"I"});
  ASSERT_EQ(r.blocks.size(), 1u);
  EXPECT_EQ(r.blocks[0].id, "I");
  ASSERT_EQ(r.observations.size(), 3u);
  EXPECT_EQ(r.observations[2].point, "D");
  std::vector<std::string> ids;
  for (const PointSpec& pt : r.points) ids.push_back(pt.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"A", "C", "D"}));  // seen, or control (C)
  ASSERT_EQ(r.distances.size(), 1u);                          // A-B leaves with B
  EXPECT_EQ(r.distances[0].to, "D");
  EXPECT_NO_THROW(ValidateProject(r));
  EXPECT_EQ(Restrict(p, {"I", "II"}).observations.size(), p.observations.size());
  EXPECT_TRUE(Restrict(p, {"III"}).blocks.empty());
}

}  // namespace
}  // namespace cib::project

// The code list: unique values and names, faults inside the status bit range, and docs/codes.csv
// equal to what `cib-codes --csv` prints from proto/codes.def.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

extern "C" {
#include "cib/codes.h"
}

namespace {

struct Entry {
  int value;
  const char* name;
};
const Entry kEntries[] = {
#define CIB_CODE(name, value, message) {value, #name},
#include "../../proto/codes.def"
#undef CIB_CODE
};

TEST(Codes, ValuesAndNamesAreUniqueAndLookedUp) {
  std::set<int> values;
  std::set<std::string> names;
  for (const auto& e : kEntries) {
    EXPECT_TRUE(values.insert(e.value).second) << "duplicate value " << e.value;
    EXPECT_TRUE(names.insert(e.name).second) << "duplicate name " << e.name;
    ASSERT_NE(cib_code_name(e.value), nullptr);
    EXPECT_STREQ(cib_code_name(e.value), e.name);
    ASSERT_NE(cib_code_message(e.value), nullptr);
    EXPECT_GT(std::string(cib_code_message(e.value)).size(), 5u);
  }
  EXPECT_EQ(cib_code_name(99), nullptr);
  EXPECT_EQ(cib_code_message(-1), nullptr);
}

TEST(Codes, FaultsFitTheStatusBitSet) {
  for (const auto& e : kEntries) {
    if (std::string(e.name).rfind("FAULT_", 0) != 0) continue;
    EXPECT_GE(e.value, CIB_FAULT_BASE) << e.name;
    EXPECT_LT(e.value, CIB_FAULT_BASE + CIB_FAULT_BITS) << e.name;
  }
}

TEST(Codes, DocsCsvIsCurrent) {
  std::string printed;
  FILE* p = popen(CIB_CODES_TOOL " --csv", "r");
  ASSERT_NE(p, nullptr);
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) printed.append(buf.data(), n);
  ASSERT_EQ(pclose(p), 0);
  std::ifstream f(CIB_CODES_CSV);
  ASSERT_TRUE(f.good()) << CIB_CODES_CSV << " is missing: run cib-codes --csv > docs/codes.csv";
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), printed) << "docs/codes.csv is stale: run cib-codes --csv > docs/codes.csv";
}

}  // namespace

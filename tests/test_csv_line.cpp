// The CSV line reader shared by the evaluation, overlay and render code.
#include <gtest/gtest.h>

#include <pcl_live_cluster/io/csv_line.h>

namespace plc = pcl::live_cluster;

TEST (CsvLine, SplitsKeepingEmptyCellsAndDroppingCarriageReturn)
{
  using V = std::vector<std::string>;
  EXPECT_EQ (plc::splitCsvLine ("a,b,c"), (V{"a", "b", "c"}));
  EXPECT_EQ (plc::splitCsvLine ("a,,c,"), (V{"a", "", "c", ""}));
  EXPECT_EQ (plc::splitCsvLine ("a,b\r"), (V{"a", "b"}));
  EXPECT_EQ (plc::splitCsvLine (",\r"), (V{"", ""}));
  EXPECT_EQ (plc::splitCsvLine (""), (V{""}));
  EXPECT_EQ (plc::splitCsvLine ("x\ry,z"), (V{"x\ry", "z"}))
      << "only a final \\r is a line ending";
}

TEST (CsvLine, NumbersAreWholeAndFinite)
{
  double v = 0.0;
  EXPECT_TRUE (plc::parseCsvNumber ("-1.5e-3", v));
  EXPECT_DOUBLE_EQ (v, -1.5e-3);
  EXPECT_TRUE (plc::parseCsvNumber ("42", v));
  EXPECT_DOUBLE_EQ (v, 42.0);
  for (const char* bad : {"", " ", "1.5x", "nan", "inf", "-inf", "1e999", "1,2"})
    EXPECT_FALSE (plc::parseCsvNumber (bad, v)) << bad;
}

TEST (CsvLine, IdsKeepAll64Bits)
{
  std::uint64_t id = 0;
  EXPECT_TRUE (plc::parseCsvId ("18446744073709551614", id));
  EXPECT_EQ (id, 18446744073709551614ull) << "a double would round this";
  EXPECT_TRUE (plc::parseCsvId ("9007199254740993", id));
  EXPECT_EQ (id, 9007199254740993ull);
  for (const char* bad : {"", "-1", "+1", "1.0", "18446744073709551616", "12a", " 1"})
    EXPECT_FALSE (plc::parseCsvId (bad, id)) << bad;
}

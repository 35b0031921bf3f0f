// The .cube reader and writer against hand-written files, good and broken. Every broken
// file must give an ag::Error (InputData) whose message names the file and the line.
#include "engine/base/error.h"
#include "engine/io/cube.h"
#include "support/scratch_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>

#include <unistd.h>

namespace fs = std::filesystem;

namespace ag {
namespace {

class CubeFiles : public test::ScratchDir {
  protected:
    // Reads a broken file and returns the message, which must start "<path>:<line>: ".
    std::string broken(const std::string& text, int line) const {
        const std::string p = write("broken.cube", text);
        try {
            read_cube(p);
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::InputData) << e.what();
            const std::string prefix = p + ":" + std::to_string(line) + ": ";
            EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u)
                << "expected the prefix " << prefix << "\nin: " << e.what();
            return e.what();
        }
        ADD_FAILURE() << "no error for:\n" << text.substr(0, 400);
        return {};
    }
};

#define EXPECT_HAS(haystack, needle)                                                               \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos)                               \
        << "expected to find: " << (needle) << "\nin: " << (haystack)

// A 2x2x2 table whose entries say where they are: entry k = (k, 10 k, 100 k) / 1000.
std::string table2(int skip = -1) {
    std::string s;
    for (int k = 0; k < 8; ++k)
        if (k != skip)
            s += std::to_string(k / 1000.0) + " " + std::to_string(k / 100.0) + " " +
                 std::to_string(k / 10.0) + "\n";
    return s;
}

TEST_F(CubeFiles, ReadsTheSpecificationsFeatures) {
    // Comments, blank lines, CRLF, tabs, TITLE with '#', domain, '+' and exponents.
    const std::string text = "# a comment\r\n"
                             "TITLE \"warm # look\"\r\n"
                             "\r\n"
                             "  LUT_3D_SIZE 2   # two per axis\r\n"
                             "DOMAIN_MIN -0.5 0 0.25\r\n"
                             "DOMAIN_MAX\t2 1 +1.5e0\r\n"
                             "0 0 0\r\n"
                             "0.001 1e-2 +0.1\r\n"
                             "\r\n"
                             "# comments may sit inside the table\r\n"
                             "0.002 0.02 0.2\r\n"
                             "0.003 0.03 0.3\t\r\n"
                             "0.004 0.04 0.4\r\n"
                             "0.005 0.05 0.5 # trailing comment\r\n"
                             "0.006 0.06 0.6\r\n"
                             "-0.007 0.07 7";
    const CubeLut lut = read_cube(write("good.cube", text));
    EXPECT_EQ(lut.title, "warm # look");
    EXPECT_TRUE(lut.is_3d);
    EXPECT_EQ(lut.size, 2u);
    EXPECT_EQ(lut.domain_min, (std::array<float, 3>{-0.5f, 0.0f, 0.25f}));
    EXPECT_EQ(lut.domain_max, (std::array<float, 3>{2.0f, 1.0f, 1.5f}));
    ASSERT_EQ(lut.data.size(), 24u);
    // Red fastest: the second line is (r=1, g=0, b=0), the third (0, 1, 0), the fifth (0, 0, 1).
    EXPECT_FLOAT_EQ(lut.at(1, 0, 0)[0], 0.001f);
    EXPECT_FLOAT_EQ(lut.at(0, 1, 0)[1], 0.02f);
    EXPECT_FLOAT_EQ(lut.at(0, 0, 1)[2], 0.4f);
    EXPECT_FLOAT_EQ(lut.at(1, 1, 1)[0], -0.007f);
    EXPECT_FLOAT_EQ(lut.at(1, 1, 1)[2], 7.0f);
}

TEST_F(CubeFiles, Reads1DAndResolveInputRange) {
    const CubeLut a = read_cube(write("a.cube", "LUT_1D_SIZE 3\nLUT_1D_INPUT_RANGE 0 4\n"
                                                "0 0 0\n0.5 0.25 0.125\n1 1 1\n"));
    EXPECT_FALSE(a.is_3d);
    EXPECT_EQ(a.size, 3u);
    EXPECT_EQ(a.entries(), 3u);
    EXPECT_EQ(a.domain_max, (std::array<float, 3>{4, 4, 4}));
    EXPECT_FLOAT_EQ(a.data[4], 0.25f);
    const CubeLut b = read_cube(write("b.cube", "TITLE untitled words\nLUT_3D_SIZE 2\n"
                                                "LUT_3D_INPUT_RANGE -1 1\n" +
                                                    table2()));
    EXPECT_EQ(b.title, "untitled words");
    EXPECT_EQ(b.domain_min, (std::array<float, 3>{-1, -1, -1}));
}

TEST_F(CubeFiles, SizeLimitsAreInclusive) {
    // 256 passes the size check: the complaint is the missing table, not the size.
    const std::string m = broken("LUT_3D_SIZE 256\n0 0 0\n", 2);
    EXPECT_HAS(m, "the table ends after 1 of the 16777216 entries LUT_3D_SIZE 256 (line 1)");
    std::string one_d = "LUT_1D_SIZE 65536\n";
    for (int i = 0; i < 65536; ++i)
        one_d += "0 0.5 1\n";
    EXPECT_EQ(read_cube(write("big1d.cube", one_d)).entries(), 65536u);
    EXPECT_EQ(read_cube(write("two.cube", "LUT_3D_SIZE 2\n" + table2())).size, 2u);
}

TEST_F(CubeFiles, WriterRoundTrips) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.5f, 4.0f);
    CubeLut lut;
    lut.title = "round \"trip\"";
    lut.size = 5;
    lut.domain_min = {-0.25f, 0.0f, 0.125f};
    lut.domain_max = {1.0f, 2.0f, 3.5f};
    lut.data.resize(lut.entries() * 3);
    for (float& v : lut.data)
        v = u(rng);
    const std::string path = (dir_ / "rt.cube").string();
    write_cube(path, lut, 9);
    const CubeLut back = read_cube(path);
    EXPECT_EQ(back.title, "round 'trip'"); // the format has no escape for quotes
    EXPECT_EQ(back.size, lut.size);
    EXPECT_EQ(back.domain_min, lut.domain_min);
    EXPECT_EQ(back.domain_max, lut.domain_max);
    ASSERT_EQ(back.data.size(), lut.data.size());
    // 9 decimals: 5e-10 of rounding, then the nearest float (half an ulp, <= 2.4e-7 at 4).
    for (size_t i = 0; i < lut.data.size(); ++i)
        EXPECT_NEAR(back.data[i], lut.data[i], 5e-10 + 2.4e-7) << i;

    const CubeLut id = identity_cube(17);
    write_cube(path, id);
    const CubeLut id_back = read_cube(path);
    ASSERT_EQ(id_back.data.size(), id.data.size());
    for (size_t i = 0; i < id.data.size(); ++i)
        EXPECT_EQ(id_back.data[i], id.data[i]) << i; // i/16 has few decimals: exact
    EXPECT_FLOAT_EQ(id.at(16, 0, 8)[0], 1.0f);
    EXPECT_FLOAT_EQ(id.at(16, 0, 8)[2], 0.5f);

    CubeLut bad = lut;
    bad.data.pop_back();
    EXPECT_THROW(write_cube(path, bad), Error);
}

TEST_F(CubeFiles, WrongEntryCountNamesTheLine) {
    // Too few: the line where the file ends.
    EXPECT_HAS(broken("LUT_3D_SIZE 2\n" + table2(3), 8),
               "the table ends after 7 of the 8 entries LUT_3D_SIZE 2 (line 1) needs");
    // Too many: the first extra line.
    EXPECT_HAS(broken("LUT_3D_SIZE 2\n" + table2() + "1 1 1\n", 10),
               "more than the 8 entries LUT_3D_SIZE 2 (line 1) needs");
    EXPECT_HAS(broken("LUT_1D_SIZE 4\n0 0 0\n1 1 1\n", 3), "ends after 2 of the 4 entries");
}

TEST_F(CubeFiles, BadNumbersNameTheLine) {
    const std::string head = "TITLE \"x\"\nLUT_3D_SIZE 2\n";
    EXPECT_HAS(broken(head + "0 0 0\n0.5 abc 0.1\n", 4), "green value: 'abc' is not a number");
    EXPECT_HAS(broken(head + "0 0 0\n0.5 0.5 0.1x\n", 4), "'0.1x' is not a number");
    EXPECT_HAS(broken(head + "nan 0 0\n", 3), "red value: 'nan' is not a finite number");
    EXPECT_HAS(broken(head + "0 0 0\n0 -inf 0\n", 4), "'-inf' is not a finite number");
    EXPECT_HAS(broken(head + "0 0 1e39\n", 3), "1e39 is outside the range of a float");
    EXPECT_HAS(broken(head + "0 0x1p3 0\n", 3), "'0x1p3' is not a number");
    EXPECT_HAS(broken(head + "0 0\n", 3), "expected three numbers (r g b), got 2 values");
    EXPECT_HAS(broken(head + "0 0 0 0\n", 3), "got 4 values");
}

TEST_F(CubeFiles, BadSizesNameTheLine) {
    EXPECT_HAS(broken("# x\nLUT_3D_SIZE 1\n", 2), "LUT_3D_SIZE 1 is out of range (2..256)");
    EXPECT_HAS(broken("LUT_3D_SIZE 300\n", 1), "LUT_3D_SIZE 300 is out of range (2..256)");
    EXPECT_HAS(broken("LUT_3D_SIZE 257\n", 1), "out of range (2..256)");
    EXPECT_HAS(broken("LUT_1D_SIZE 65537\n", 1), "LUT_1D_SIZE 65537 is out of range (2..65536)");
    EXPECT_HAS(broken("LUT_3D_SIZE 17.5\n", 1), "LUT_3D_SIZE 17.5 is not an integer");
    EXPECT_HAS(broken("LUT_3D_SIZE big\n", 1), "LUT_3D_SIZE: 'big' is not a number");
    EXPECT_HAS(broken("LUT_3D_SIZE\n", 1), "LUT_3D_SIZE needs one integer, got 0 values");
    EXPECT_HAS(broken("LUT_3D_SIZE 2 2\n", 1), "needs one integer, got 2 values");
}

TEST_F(CubeFiles, MissingOrDoubleSizeNamesTheLine) {
    EXPECT_HAS(broken("TITLE \"t\"\n\n0 0 0\n", 3), "table data before LUT_3D_SIZE or LUT_1D_SIZE");
    EXPECT_HAS(broken("TITLE \"t\"\n# nothing else\n", 2),
               "no LUT_3D_SIZE or LUT_1D_SIZE in the file");
    EXPECT_HAS(broken("", 0), "no LUT_3D_SIZE or LUT_1D_SIZE in the file (it is empty)");
    EXPECT_HAS(broken("LUT_3D_SIZE 2\nLUT_1D_SIZE 4\n", 2),
               "LUT_1D_SIZE given, but LUT_3D_SIZE 2 was already given on line 1: a file holds "
               "one table");
    EXPECT_HAS(broken("LUT_3D_SIZE 2\nLUT_3D_SIZE 2\n", 2), "already given on line 1");
}

TEST_F(CubeFiles, BadKeywordsAndDomainsNameTheLine) {
    EXPECT_HAS(broken("LUT_3D_SIZE 2\nLUT_4D_SIZE 2\n", 2),
               "unknown keyword 'LUT_4D_SIZE' (expected one of TITLE, LUT_3D_SIZE");
    EXPECT_HAS(broken("lut_3d_size 2\n", 1), "unknown keyword 'lut_3d_size'");
    EXPECT_HAS(broken("LUT_3D_SIZE 2\n0 0 0\nDOMAIN_MIN 0 0 0\n", 3),
               "keyword DOMAIN_MIN after the table began on line 2");
    EXPECT_HAS(broken("LUT_3D_SIZE 2\n" + table2() + "TITLE \"late\"\n", 10),
               "keyword TITLE after the table began on line 2");
    EXPECT_HAS(broken("DOMAIN_MIN 0 0 0\nDOMAIN_MIN 0 0 0\n", 2),
               "DOMAIN_MIN given twice (first on line 1)");
    EXPECT_HAS(broken("DOMAIN_MIN 0 1 0\nDOMAIN_MAX 1 0.5 1\n", 2),
               "the domain is empty in green: DOMAIN_MIN 1 is not below DOMAIN_MAX 0.5");
    EXPECT_HAS(broken("DOMAIN_MAX 1 1\n", 1), "DOMAIN_MAX needs three numbers (r g b), got 2");
    EXPECT_HAS(broken("LUT_3D_INPUT_RANGE 1 1\n", 1), "the domain is empty in red");
    EXPECT_HAS(broken("DOMAIN_MIN 0 0 0\nLUT_3D_INPUT_RANGE 0 1\n", 2),
               "LUT_3D_INPUT_RANGE and DOMAIN_MIN/DOMAIN_MAX both set the domain (line 1)");
    EXPECT_HAS(broken("TITLE \"open\n", 1), "TITLE: the closing quote is missing");
    EXPECT_HAS(broken("TITLE \"a\" b\n", 1), "TITLE: unexpected text after the closing quote");
    EXPECT_HAS(broken("TITLE \"a\"\nTITLE \"b\"\n", 2), "TITLE given twice (first on line 1)");
}

TEST_F(CubeFiles, NotACubeFile) {
    EXPECT_HAS(broken("LUT_3D_SIZE 2\n" + std::string(5000, '1') + "\n", 2), "line longer than");
    EXPECT_HAS(broken(std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16), 1),
               "table data before LUT_3D_SIZE");
    EXPECT_HAS(broken("LUT_3D_SIZE 2\nDOMAIN_MAX 1 0 1\n0 0 0\n", 2),
               "the domain is empty in green");
    auto message = [](const std::function<void()>& f) -> std::string {
        try {
            f();
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::InputData);
            return e.what();
        }
        return "no error";
    };
    const std::string missing = (dir_ / "missing.cube").string();
    EXPECT_EQ(message([&] { read_cube(missing); }), missing + ": no such .cube file");
    EXPECT_EQ(message([&] { read_cube(dir_.string()); }), dir_.string() + ": not a regular file");
    EXPECT_EQ(message([&] { read_cube("/dev/zero"); }), "/dev/zero: not a regular file");
    // parse_cube names what it was given.
    EXPECT_HAS(message([] { parse_cube("LUT_3D_SIZE 0\n", "inline"); }),
               "inline:1: LUT_3D_SIZE 0 is out of range");
}

// A file that is not a LUT (a terminal escape, a line of /etc/passwd) is quoted escaped
// and capped: the raw bytes reached the terminal before.
TEST_F(CubeFiles, EchoedTokensAreEscapedAndCapped) {
    const std::string m = broken("LUT_3D_SIZE 2\n\x1b[2J" + std::string(2000, 'a') + " 1 2\n", 2);
    EXPECT_EQ(m.find('\x1b'), std::string::npos) << m;
    EXPECT_NE(m.find("\\x1b[2J"), std::string::npos) << m;
    EXPECT_LT(m.size(), 700u) << m;
}

} // namespace
} // namespace ag

#include "partrans/io/atomic_file.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "partrans/core/error.hpp"
#include "temp_folder.hpp"

namespace fs = std::filesystem;
using partrans::IoError;
using partrans::io::write_atomically;
using partrans::io::write_text_atomically;
using partrans::io::testing::TempFolder;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(WriteTextAtomically, WritesTheTextAndLeavesNoTemporary) {
  TempFolder dir;
  const std::string path = dir.file("out.txt");
  write_text_atomically(path, "first line\nsecond line\n");
  EXPECT_EQ(slurp(path), "first line\nsecond line\n");
  EXPECT_THAT(dir.entries(), ElementsAre("out.txt"));
}

TEST(WriteTextAtomically, KeepsEmbeddedNulAndBinaryBytes) {
  TempFolder dir;
  const std::string path = dir.file("bin.dat");
  const std::string text("a\0b\xff\n", 5);
  write_text_atomically(path, text);
  EXPECT_EQ(slurp(path), text);
}

TEST(WriteTextAtomically, ReplacesAnExistingFile) {
  TempFolder dir;
  const std::string path = dir.file("out.txt");
  write_text_atomically(path, "a much longer old content\n");
  write_text_atomically(path, "new\n");
  EXPECT_EQ(slurp(path), "new\n");
  EXPECT_THAT(dir.entries(), ElementsAre("out.txt"));
}

TEST(WriteTextAtomically, MissingFolderIsAnIoErrorNamingThePath) {
  TempFolder dir;
  const std::string path = dir.file("no/such/folder/out.txt");
  EXPECT_THAT([&] { write_text_atomically(path, "x"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("does not exist"))));
  EXPECT_THAT(dir.entries(), IsEmpty());
}

TEST(WriteTextAtomically, FolderInTheWayIsAnIoError) {
  TempFolder dir;
  fs::create_directory(dir.path() / "taken");
  const std::string path = dir.file("taken");
  EXPECT_THAT([&] { write_text_atomically(path, "x"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("folder"))));
  EXPECT_THAT(dir.entries(), ElementsAre("taken"));
}

TEST(WriteTextAtomically, PathWithoutFileNameIsAnIoError) {
  TempFolder dir;
  const std::string path = dir.path().string() + "/";
  EXPECT_THAT([&] { write_text_atomically(path, "x"); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("file name"))));
}

TEST(WriteTextAtomically, RelativeNameGoesToTheWorkingFolder) {
  TempFolder dir;
  const fs::path old = fs::current_path();
  fs::current_path(dir.path());
  write_text_atomically("plain.txt", "here\n");
  fs::current_path(old);
  EXPECT_EQ(slurp(dir.file("plain.txt")), "here\n");
  EXPECT_THAT(dir.entries(), ElementsAre("plain.txt"));
}

TEST(WriteAtomically, TemporaryIsHiddenInTheDestinationFolder) {
  TempFolder dir;
  const std::string path = dir.file("result.vtp");
  std::string seen;
  write_atomically(path, [&](const std::string& temporary) {
    seen = temporary;
    EXPECT_FALSE(fs::exists(path)) << "the destination must not appear before the rename";
    std::ofstream(temporary) << "data";
  });
  EXPECT_EQ(fs::path(seen).parent_path(), dir.path());
  EXPECT_THAT(fs::path(seen).filename().string(), StartsWith(".result.vtp.tmp-"));
  EXPECT_FALSE(fs::exists(seen));
  EXPECT_EQ(slurp(path), "data");
  EXPECT_THAT(dir.entries(), ElementsAre("result.vtp"));
}

TEST(WriteAtomically, TemporariesAreDistinctPerCall) {
  TempFolder dir;
  std::string first, second;
  write_atomically(dir.file("a"), [&](const std::string& t) { first = t; std::ofstream(t) << 1; });
  write_atomically(dir.file("a"), [&](const std::string& t) { second = t; std::ofstream(t) << 2; });
  EXPECT_NE(first, second);
}

TEST(WriteAtomically, ThrowingWriterLeavesNoFileAndPropagates) {
  TempFolder dir;
  const std::string path = dir.file("out.vti");
  EXPECT_THAT(
      [&] {
        write_atomically(path, [](const std::string& temporary) {
          std::ofstream(temporary) << "half of the con";
          throw std::runtime_error("writer failed midway");
        });
      },
      ThrowsMessage<std::runtime_error>("writer failed midway"));
  EXPECT_FALSE(fs::exists(path));
  EXPECT_THAT(dir.entries(), IsEmpty());
}

TEST(WriteAtomically, ThrowingWriterKeepsTheOldDestination) {
  TempFolder dir;
  const std::string path = dir.file("out.txt");
  write_text_atomically(path, "old and complete\n");
  EXPECT_THROW(write_atomically(path,
                                [](const std::string& temporary) {
                                  std::ofstream(temporary) << "new but";
                                  throw IoError("disk full");
                                }),
               IoError);
  EXPECT_EQ(slurp(path), "old and complete\n");
  EXPECT_THAT(dir.entries(), ElementsAre("out.txt"));
}

TEST(WriteAtomically, WriterThatCreatesNothingIsAnIoError) {
  TempFolder dir;
  const std::string path = dir.file("out.txt");
  EXPECT_THAT([&] { write_atomically(path, [](const std::string&) {}); },
              ThrowsMessage<IoError>(AllOf(StartsWith(path + ": "), HasSubstr("did not create"))));
  EXPECT_THAT(dir.entries(), IsEmpty());
}

#pragma once
/// @file test_tree.hpp
/// Tests only: a temporary directory holding a fake device tree for a board
/// (fake_tree.hpp), removed at the end of the test.

#include "balancebot/robot/fake_tree.hpp"

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

namespace bb::testing {

class TempTree {
 public:
  explicit TempTree(const Board& board, const FakeTreeOptions& options = {}) {
    std::random_device rd;
    dir_ = (std::filesystem::temp_directory_path() / ("bb-robot-" + std::to_string(rd()) + std::to_string(rd()))).string();
    write_fake_tree(board, dir_, options);
  }
  ~TempTree() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  TempTree(const TempTree&) = delete;
  TempTree& operator=(const TempTree&) = delete;
  [[nodiscard]] const std::string& root() const { return dir_; }
  [[nodiscard]] std::string path(const std::string& p) const { return dir_ + p; }
  [[nodiscard]] std::string read(const std::string& p) const {
    std::ifstream in(path(p));
    std::string s;
    std::getline(in, s);
    return s;
  }
  void write(const std::string& p, const std::string& text) const {
    std::ofstream out(path(p), std::ios::trunc);
    out << text;
  }

 private:
  std::string dir_;
};

}  // namespace bb::testing

#pragma once
/// @file test_tree.hpp
/// Tests only: a temporary directory holding a fake device tree for a board
/// (fake_tree.hpp) with the kernel's rules for its files installed
/// (fake_kernel.hpp), removed at the end of the test.

#include "balancebot/robot/fake_kernel.hpp"
#include "balancebot/robot/fake_tree.hpp"

#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>

namespace bb::testing {

class TempTree {
 public:
  explicit TempTree(const Board& board, const FakeTreeOptions& options = {}) {
    std::random_device rd;
    dir_ = (std::filesystem::temp_directory_path() / ("bb-robot-" + std::to_string(rd()) + std::to_string(rd()))).string();
    write_fake_tree(board, dir_, options);
    kernel_ = std::make_unique<FakeKernel>(dir_);
  }
  ~TempTree() {
    kernel_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  TempTree(const TempTree&) = delete;
  TempTree& operator=(const TempTree&) = delete;
  [[nodiscard]] const std::string& root() const { return dir_; }
  [[nodiscard]] FakeKernel& kernel() const { return *kernel_; }
  [[nodiscard]] std::string path(const std::string& p) const { return dir_ + p; }
  [[nodiscard]] std::string read(const std::string& p) const {
    std::ifstream in(path(p));
    std::string s;
    std::getline(in, s);
    return s;
  }
  /// Writes as the device itself would (past the kernel's rules).
  void write(const std::string& p, const std::string& text) const {
    std::ofstream out(path(p), std::ios::trunc);
    out << text;
  }

 private:
  std::string dir_;
  std::unique_ptr<FakeKernel> kernel_;
};

}  // namespace bb::testing

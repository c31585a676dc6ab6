#pragma once
/// @file detect.hpp
/// Which built-in board fits the running machine (`balancebot board --detect`):
/// for each board, the device-tree model, the kernel release and every sysfs
/// and /dev path its drivers would open, each with a reason.

#include "balancebot/robot/board.hpp"

#include <string>
#include <vector>

namespace bb {

struct MachineFacts {
  std::string model;           ///< /proc/device-tree/model; empty if absent
  std::string kernel_release;  ///< /proc/sys/kernel/osrelease
  int kernel_major = -1;       ///< -1 when unknown
};

MachineFacts read_machine_facts(const std::string& root);

struct BoardFinding {
  bool ok = false;
  std::string what;  ///< "model 'TI AM335x BeagleBone Blue' contains 'BeagleBone Blue'"
};

struct BoardCheck {
  std::string board;
  std::vector<BoardFinding> findings;
  [[nodiscard]] bool matches() const {
    for (const auto& f : findings)
      if (!f.ok) return false;
    return !findings.empty();
  }
};

/// Every check of `board` against the machine under `root`.
BoardCheck check_board(const Board& board, const std::string& root, const MachineFacts& facts);

/// check_board for every built-in board, in builtin_board_names() order.
std::vector<BoardCheck> detect_builtin_boards(const std::string& root);

}  // namespace bb

/// `balancebot board`: the built-in boards (--list, --show NAME), which one
/// fits this machine (--detect), the board-file reference (--reference), a
/// board file checked (--check FILE) and a fake device tree for rehearsal and
/// tests (--fake-tree DIR).
#include "command.hpp"

#include "balancebot/robot/board.hpp"
#include "balancebot/robot/detect.hpp"
#include "balancebot/robot/fake_tree.hpp"

#include <nlohmann/json.hpp>

#include <iostream>
#include <memory>

namespace bb::app {
namespace {

struct BoardOptions {
  bool json = false;
  bool list = false;
  bool detect = false;
  bool reference = false;
  std::string show, check, fake_tree, board = "bbblue-5x", root = "/", kernel, model;
  bool kernel_imu_driver = false;
};

int run_detect(const BoardOptions& o) {
  const auto checks = detect_builtin_boards(o.root);
  const MachineFacts facts = read_machine_facts(o.root);
  std::string match;
  for (const auto& c : checks)
    if (c.matches() && match.empty()) match = c.board;
  if (o.json) {
    nlohmann::json j = {{"model", facts.model}, {"kernel_release", facts.kernel_release}, {"match", match.empty() ? nullptr : nlohmann::json(match)}};
    j["boards"] = nlohmann::json::array();
    for (const auto& c : checks) {
      nlohmann::json f = nlohmann::json::array();
      for (const auto& x : c.findings) f.push_back({{"ok", x.ok}, {"what", x.what}});
      j["boards"].push_back({{"name", c.board}, {"matches", c.matches()}, {"findings", f}});
    }
    std::cout << j.dump(2) << "\n";
  } else {
    for (const auto& c : checks) {
      std::cout << c.board << ": " << (c.matches() ? "matches" : "does not match") << "\n";
      for (const auto& x : c.findings) std::cout << "  " << (x.ok ? "[ok] " : "[no] ") << x.what << "\n";
    }
    if (match.empty())
      std::cout << "no built-in board matches this machine: write a board file (balancebot board --show bbblue-5x is a start; "
                   "docs/robot.md lists every key)\n";
    else
      std::cout << "board: " << match << "\n";
  }
  return match.empty() ? 1 : 0;
}

void setup_board(CLI::App& root) {
  auto o = std::make_shared<BoardOptions>();
  CLI::App* sub = root.add_subcommand("board", "Built-in board files, and which one fits this machine (--detect)");
  sub->add_flag("--list", o->list, "List the built-in boards");
  sub->add_option("--show", o->show, "Print a built-in board's YAML")->type_name("NAME");
  sub->add_flag("--detect", o->detect, "Say which built-in board matches the running machine and why (exit 1: none)");
  sub->add_option("--check", o->check, "Check a board file (or built-in name) and print it back")->type_name("FILE|NAME");
  sub->add_flag("--reference", o->reference, "Print the Markdown reference of every board-file key");
  sub->add_option("--fake-tree", o->fake_tree, "Write a fake device tree for --board under DIR (for hw-check --root DIR --fake-devices)")
      ->type_name("DIR");
  sub->add_option("--board", o->board, "Board for --fake-tree (file or built-in name)")->type_name("FILE|NAME");
  sub->add_option("--kernel", o->kernel, "Kernel release written by --fake-tree (default: one that --detect matches with the board)");
  sub->add_option("--model", o->model, "Device-tree model written by --fake-tree (default: TI AM335x BeagleBone Blue)");
  sub->add_flag("--kernel-imu-driver", o->kernel_imu_driver, "--fake-tree: show the IMU as held by the kernel's inv-mpu6050-i2c driver");
  sub->add_option("--root", o->root, "Root directory the machine's /sys, /proc and /dev are under (default /)")->type_name("DIR");
  sub->add_flag("--json", o->json, "Machine-readable JSON on stdout");
  sub->footer(
      "\nExamples:\n"
      "  balancebot board --list                              # the built-in board files\n"
      "  balancebot board --fake-tree fake --board bbblue-5x  # a fake device tree for hw-check --root fake\n");
  sub->callback([o] {
    if (o->list) {
      for (const auto& n : builtin_board_names()) std::cout << n << "  " << load_board(n).description << "\n";
    } else if (!o->show.empty()) {
      const std::string yaml = builtin_board_yaml(o->show);
      if (yaml.empty()) throw UsageError("no built-in board named '" + o->show + "' (balancebot board --list)");
      std::cout << yaml;
    } else if (o->detect) {
      if (const int rc = run_detect(*o); rc != 0) throw std::runtime_error("no built-in board matches this machine");
    } else if (!o->check.empty()) {
      try {
        const Board b = load_board(o->check);
        std::cout << (o->json ? nlohmann::json{{"valid", true}, {"name", b.name}}.dump() : "ok: " + b.name) << "\n";
      } catch (const BoardError& e) {
        throw UsageError(e.what());
      }
    } else if (o->reference) {
      std::cout << board_reference_markdown();
    } else if (!o->fake_tree.empty()) {
      Board b;
      try {
        b = load_board(o->board);
      } catch (const BoardError& e) {
        throw UsageError(e.what());
      }
      FakeTreeOptions fo;
      fo.kernel_release = !o->kernel.empty() ? o->kernel : fake_kernel_release(b);
      if (!o->model.empty()) fo.model = o->model;
      fo.kernel_imu_driver = o->kernel_imu_driver;
      write_fake_tree(b, o->fake_tree, fo);
      std::cout << "wrote a fake " << b.name << " device tree under " << o->fake_tree << " (kernel " << fo.kernel_release << ")\n";
    } else {
      throw UsageError("board: give one of --list, --show NAME, --detect, --check FILE, --reference, --fake-tree DIR");
    }
  });
}

}  // namespace
BB_REGISTER_COMMAND("board", setup_board);
}  // namespace bb::app

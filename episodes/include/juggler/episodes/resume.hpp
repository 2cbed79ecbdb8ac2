#pragma once
// `--resume DIR`: the key that says what made a run, checked before a resume.
// Not real-time code: everything here allocates and throws.
#include <string>

namespace juggler::episodes {

/// `--resume DIR` of a campaign or a tune: `DIR/resume.key`, lines `NAME=VALUE` naming what makes
/// the run (the binary, the files and their contents, seeds, counts, options). A fresh run writes
/// it; a resume compares it with its own and throws cfg::ConfigError `PROGRAM: --resume DIR: ...`
/// naming the first line that differs (or a directory without one).
void write_resume_key(const std::string& dir, const std::string& key);
void check_resume_key(const std::string& program, const std::string& dir, const std::string& key);
/// A stable 64-bit digest (FNV-1a, hex) of `text`: the resume key's stand-in for a file's contents.
[[nodiscard]] std::string digest(const std::string& text);
/// digest() of a config as loaded with its `base:` chain (an edit to any file of it changes it).
[[nodiscard]] std::string config_digest(const std::string& config_file);
/// The command line to resume this one: `juggler SUBCOMMAND ARGS`, `--out X` (and any
/// `--resume`) replaced by `--resume out_dir`.
[[nodiscard]] std::string resume_command(int argc, char** argv, const std::string& out_dir);

}  // namespace juggler::episodes

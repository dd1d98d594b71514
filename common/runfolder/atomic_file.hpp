#pragma once
/// Writing a run-folder file so that a reader (or a crash) never sees it half written: the text
/// goes to <file>.tmp in the same folder, is flushed to disk, and is renamed over <file>.
#include <filesystem>
#include <optional>
#include <string>

namespace teleop::runfolder {

/// Writes `text` to `file` atomically; returns what went wrong (naming the file), or nothing.
/// On failure `file` is left as it was and no temporary file remains.
std::optional<std::string> write_file_atomically(const std::filesystem::path& file, const std::string& text);

}  // namespace teleop::runfolder

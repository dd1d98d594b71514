#include "agent_packet.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace teleop::agent {

bool is_safe_relative_name(const std::string& name) {
  if (name.empty() || name.front() == '/') return false;
  std::size_t start = 0;
  while (start <= name.size()) {
    const auto slash = name.find('/', start);
    const auto seg = name.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (seg.empty() || seg == "." || seg == "..") return false;
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return true;
}

std::vector<Packet> file_packets(const std::filesystem::path& path, const std::string& name, const Packet& header) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream all;
  all << in.rdbuf();
  const std::string bytes = all.str();
  const auto parts = static_cast<uint32_t>(bytes.empty() ? 1 : (bytes.size() + kPartBytes - 1) / kPartBytes);
  std::vector<Packet> out;
  out.reserve(parts);
  for (uint32_t i = 0; i < parts; ++i) {
    Packet p = header;
    p.kind = Kind::file;
    p.name = name;
    p.part = i;
    p.parts = parts;
    p.data = bytes.substr(static_cast<std::size_t>(i) * kPartBytes, kPartBytes);
    out.push_back(std::move(p));
  }
  return out;
}

std::optional<std::filesystem::path> FileAssembler::add(const Packet& p) {
  if (!is_safe_relative_name(p.name)) throw std::runtime_error("file part with an unsafe name '" + p.name + "' refused");
  if (p.parts == 0 || p.part >= p.parts || p.data.size() > kPartBytes)
    throw std::runtime_error("file '" + p.name + "': inconsistent part " + std::to_string(p.part) + " of " +
                             std::to_string(p.parts));
  auto& f = pending_[p.name];
  if (f.parts != 0 && f.parts != p.parts)
    throw std::runtime_error("file '" + p.name + "': part count changed from " + std::to_string(f.parts) + " to " +
                             std::to_string(p.parts));
  f.parts = p.parts;
  f.got[p.part] = p.data;
  if (f.got.size() < f.parts) return std::nullopt;
  const auto path = root_ / p.name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  std::size_t n = 0;
  for (const auto& [i, bytes] : f.got) {
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    n += bytes.size();
  }
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
  pending_.erase(p.name);
  ++files_;
  bytes_ += n;
  return path;
}

std::vector<std::string> FileAssembler::incomplete() const {
  std::vector<std::string> out;
  for (const auto& [name, f] : pending_) out.push_back(name);
  return out;
}

}  // namespace teleop::agent

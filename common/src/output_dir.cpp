// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/output_dir.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "ringfrag/common/config.hpp"

namespace ringfrag {

void prepare_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw ConfigError("--out", "cannot create the output directory '" + dir + "'" +
                                   (ec ? ": " + ec.message() : std::string()));
}

AtomicFile::AtomicFile(std::string final_path)
    : final_(std::move(final_path)), temporary_(final_ + ".tmp") {}

AtomicFile::~AtomicFile() {
  if (!committed_) std::remove(temporary_.c_str());
}

void AtomicFile::commit() {
  std::error_code ec;
  std::filesystem::rename(temporary_, final_, ec);
  if (ec) throw std::runtime_error("cannot move " + temporary_ + " into place: " + ec.message());
  committed_ = true;
}

void write_text_file(const std::string& path, const std::string& text) {
  AtomicFile file(path);
  {
    std::ofstream out(file.temporary_path());
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + path);
  }
  file.commit();
}

void write_json_file(const std::string& path, const nlohmann::json& document) {
  write_text_file(path, document.dump(2) + "\n");
}

}  // namespace ringfrag

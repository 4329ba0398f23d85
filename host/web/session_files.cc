#include "session_files.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace cib::web {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

Resolved No(int status, const std::string& why) {
  Resolved r;
  r.http_status = status;
  r.reason = why;
  return r;
}

bool PlainName(const std::string& c) {
  return !c.empty() && c != "." && c != ".." && c[0] != '.' && c.find('\0') == std::string::npos &&
         c.find('\\') == std::string::npos && c.find('/') == std::string::npos;
}

// "a" inside "dir" (both canonical): dir is a prefix of a at a component boundary.
bool Inside(const fs::path& a, const fs::path& dir) {
  const std::string s = a.string(), d = dir.string();
  return s.size() > d.size() && s.compare(0, d.size(), d) == 0 && s[d.size()] == '/';
}

}  // namespace

bool HasEncodedSeparator(const std::string& raw) {
  std::string t = raw;
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
  return t.find("%2f") != std::string::npos || t.find("%5c") != std::string::npos || t.find("%00") != std::string::npos;
}

Resolved ResolveSessionFile(const std::string& sessions_dir, const std::string& id, const std::string& file) {
  if (!PlainName(id)) return No(400, "session id \"" + id.substr(0, 64) + "\" is not a folder name");
  std::vector<std::string> parts;
  std::stringstream ss(file);
  std::string c;
  while (std::getline(ss, c, '/')) parts.push_back(c);
  if (parts.empty() || (!file.empty() && file.back() == '/')) return No(400, "no file named");
  for (const std::string& p : parts)
    if (!PlainName(p)) return No(400, "\"" + file.substr(0, 128) + "\" is not a file of the session (component \"" + p.substr(0, 32) + "\")");
  std::error_code ec;
  const fs::path root = fs::canonical(sessions_dir, ec);
  if (ec) return No(404, "no sessions folder");
  const fs::path session = fs::canonical(root / id, ec);
  if (ec || !Inside(session, root) || !fs::is_regular_file(session / "manifest.json"))
    return No(404, "no session \"" + id + "\"");
  fs::path target = session;
  for (const std::string& p : parts) target /= p;
  const fs::path real = fs::canonical(target, ec);
  if (ec) return No(404, "no file \"" + file + "\" in session " + id);
  if (!Inside(real, session)) return No(403, "\"" + file + "\" leads out of the session's folder");
  if (!fs::is_regular_file(real)) return No(404, "\"" + file + "\" is not a file");
  Resolved r;
  r.ok = true;
  r.http_status = 200;
  r.path = real.string();
  return r;
}

json ListSessions(const std::string& sessions_dir) {
  json out = json::array();
  std::error_code ec;
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(sessions_dir, ec))
    if (e.is_directory() && fs::is_regular_file(e.path() / "manifest.json") && PlainName(e.path().filename().string()))
      dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end(), [](const fs::path& a, const fs::path& b) { return a.filename() > b.filename(); });
  for (const fs::path& d : dirs) {
    json s = {{"id", d.filename().string()}, {"files", json::array()}};
    // The state and the counts the session wrote itself.
    std::ifstream st(d / "manifest.json");
    const json state = json::parse(st, nullptr, false);
    if (state.is_object()) s["state"] = state.value("state", "");
    int frames = 0;
    std::ifstream fr(d / "frames.jsonl");
    for (std::string line; std::getline(fr, line);) frames += !line.empty();
    s["frames"] = frames;
    for (const char* f : {"report.txt", "project.json", "manifest.json", "events.jsonl", "frames.jsonl", "bus.lcmlog"})
      if (fs::is_regular_file(d / f)) s["files"].push_back(f);
    for (const char* sub : {"results", "plots"}) {
      std::vector<std::string> files;
      for (const auto& e : fs::recursive_directory_iterator(d / sub, ec))
        if (e.is_regular_file()) files.push_back(fs::relative(e.path(), d).string());
      std::sort(files.begin(), files.end());
      for (const std::string& f : files) s["files"].push_back(f);
    }
    out.push_back(s);
  }
  return out;
}

std::string ContentType(const std::string& file) {
  const std::string ext = fs::path(file).extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".txt" || ext == ".jsonl") return "text/plain; charset=utf-8";
  if (ext == ".png") return "image/png";
  if (ext == ".jpg") return "image/jpeg";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".pdf") return "application/pdf";
  return "application/octet-stream";
}

}  // namespace cib::web

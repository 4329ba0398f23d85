// Which file of the sessions folder a download may name: GET /sessions/<id>/<file> resolves here.
// Pure logic on paths (and the file system's answer for symlinks), so the refusals are testable:
//   * the id is one folder name (no '/', not '.' or '..', not hidden) of a folder that has a
//     manifest.json;
//   * the file is a relative path of plain names: no '..' or '.' component, no empty component, no
//     backslash, no NUL, nothing hidden;
//   * the raw request target carries no encoded slash, backslash or NUL (%2F, %5C, %00): a file
//     name never needs one;
//   * after resolving every symlink, the file is a regular file inside that session's folder.
#ifndef CIB_WEB_SESSION_FILES_H
#define CIB_WEB_SESSION_FILES_H

#include <nlohmann/json.hpp>

#include <string>

namespace cib::web {

struct Resolved {
  bool ok = false;
  std::string path;    // the file (canonical) when ok
  int http_status = 404;
  std::string reason;  // why not, one line
};

// True if the raw target has an encoded '/', '\' or NUL.
bool HasEncodedSeparator(const std::string& raw_target);
Resolved ResolveSessionFile(const std::string& sessions_dir, const std::string& id, const std::string& file);
// The sessions of the folder, newest first: id, state, frames, and the files to download (reports,
// results, plots, the project, the bus log), relative to the session.
nlohmann::json ListSessions(const std::string& sessions_dir);
// Content type for a file name's extension.
std::string ContentType(const std::string& file);

}  // namespace cib::web

#endif

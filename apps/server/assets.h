#pragma once
// The front end's files, compiled into the program (embed_assets.cpp writes the table at build
// time from the bundle in the build folder). The server answers GET requests from this fixed
// table only, by exact path: it never opens a file named by a request.
#include <cstddef>
#include <string_view>

namespace cloudcurves::server {

struct Asset {
  const char* path;  // "/index.html", "/app.js", ...
  const char* mime;
  const unsigned char* data;
  std::size_t size;
};

struct AssetTable {
  const Asset* assets = nullptr;
  std::size_t count = 0;
};

// The table compiled into this program; empty when the front end was not built (no node or no
// `npm ci` at build time).
const AssetTable& embedded_assets();

// The asset at exactly `path` ("/" means "/index.html"), or nullptr.
const Asset* find_asset(const AssetTable& table, std::string_view path);

// The page served at "/" when the table has no index.html: says how to build the front end.
std::string_view fallback_page();

}  // namespace cloudcurves::server

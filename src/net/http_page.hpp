#pragma once
// The browser view's page: src/net/web/index.html with view.css and view.js inlined, embedded
// at build time (web/embed.cmake) so the view works offline, with nothing fetched from elsewhere.

#include <string_view>

namespace tofnav::net {

/// The whole page, UTF-8 HTML.
std::string_view view_page();

}  // namespace tofnav::net

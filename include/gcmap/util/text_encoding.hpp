#pragma once
// Text encodings for embedding data in XML and HTML: base64 and XML escaping.
#include <string>
#include <string_view>

namespace gcmap::util {

/// Standard base64 (RFC 4648, with padding), for GIfTI data arrays and data: URLs in HTML pages.
std::string base64_encode(std::string_view bytes);
/// Text with & < > " escaped, for XML and HTML.
std::string xml_escape(std::string_view text);

}  // namespace gcmap::util

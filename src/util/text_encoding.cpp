#include "gcmap/util/text_encoding.hpp"

namespace gcmap::util {

std::string base64_encode(std::string_view in) {
  static const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out((in.size() + 2) / 3 * 4, '=');
  char* o = out.data();
  const auto* p = reinterpret_cast<const unsigned char*>(in.data());
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3, o += 4) {
    const unsigned v = (unsigned(p[i]) << 16) | (unsigned(p[i + 1]) << 8) | p[i + 2];
    o[0] = a[v >> 18], o[1] = a[(v >> 12) & 63], o[2] = a[(v >> 6) & 63], o[3] = a[v & 63];
  }
  if (i < in.size()) {  // one or two bytes left: padded with '='
    unsigned v = unsigned(p[i]) << 16;
    if (i + 1 < in.size()) v |= unsigned(p[i + 1]) << 8;
    o[0] = a[v >> 18], o[1] = a[(v >> 12) & 63];
    if (i + 1 < in.size()) o[2] = a[(v >> 6) & 63];
  }
  return out;
}

std::string xml_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

}  // namespace gcmap::util

#include "fuzz_mutate.hpp"

#include <cctype>
#include <sstream>

namespace crushlab::fuzz {

namespace {

struct Span {
  size_t begin, end;
};

std::vector<std::string> lines_of(const std::string& t) {
  std::vector<std::string> v;
  std::stringstream ss(t);
  for (std::string l; std::getline(ss, l);) v.push_back(l);
  return v;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& l : v) s += l + "\n";
  return s;
}

// Number tokens: after a separator (or a line's start), up to a separator; not in '%' directives.
// In YAML a number must be a whole scalar (not a word of a text): the nearest non-blank before it is
// ':', '[', ',', '{', a list's '-' or a line's start, after it ',', ']', '}' or the line's end.
bool whole_scalar(const std::string& t, size_t b, size_t e) {
  size_t p = b;
  while (p > 0 && (t[p - 1] == ' ' || t[p - 1] == '\t')) --p;
  if (p > 0 && t[p - 1] == '-') {
    size_t q = p - 1;
    while (q > 0 && (t[q - 1] == ' ' || t[q - 1] == '\t')) --q;
    if (q > 0 && t[q - 1] != '\n') return false;
  } else if (p > 0 && std::string(":[,{\n").find(t[p - 1]) == std::string::npos) {
    return false;
  }
  while (e < t.size() && (t[e] == ' ' || t[e] == '\t')) ++e;
  return e == t.size() || std::string(",]}\n").find(t[e]) != std::string::npos;
}

std::vector<Span> numbers(const std::string& t, bool yaml) {
  std::vector<Span> out;
  bool directive = false;
  for (size_t i = 0; i < t.size(); ++i) {
    if (i == 0 || t[i - 1] == '\n') directive = t[i] == '%';
    if (directive) continue;
    const bool start = i == 0 || std::string(" \t[,:{\n").find(t[i - 1]) != std::string::npos;
    if (!start) continue;
    size_t j = i;
    if (j < t.size() && (t[j] == '-' || t[j] == '+')) ++j;
    const size_t digits = j;
    while (j < t.size() && (std::isdigit(static_cast<unsigned char>(t[j])) || t[j] == '.')) ++j;
    if (j == digits || (!std::isdigit(static_cast<unsigned char>(t[j - 1])) && j - digits == 1)) continue;
    if (j < t.size() && (t[j] == 'e' || t[j] == 'E')) {
      size_t k = j + 1;
      if (k < t.size() && (t[k] == '-' || t[k] == '+')) ++k;
      const size_t e0 = k;
      while (k < t.size() && std::isdigit(static_cast<unsigned char>(t[k]))) ++k;
      if (k > e0) j = k;
    }
    if (j < t.size() && std::string(" \t,]}\r\n").find(t[j]) == std::string::npos) continue;
    if (!yaml || whole_scalar(t, i, j)) out.push_back({i, j});
    i = j - 1;
  }
  return out;
}

// Keys: an identifier followed by ':' and a blank or the line's end.
std::vector<Span> keys(const std::string& t) {
  std::vector<Span> out;
  for (size_t i = 0; i < t.size(); ++i) {
    if (!(std::isalpha(static_cast<unsigned char>(t[i])) || t[i] == '_')) continue;
    if (i > 0 && (std::isalnum(static_cast<unsigned char>(t[i - 1])) || t[i - 1] == '_' || t[i - 1] == '.' || t[i - 1] == '/')) continue;
    size_t j = i;
    while (j < t.size() && (std::isalnum(static_cast<unsigned char>(t[j])) || t[j] == '_')) ++j;
    if (j < t.size() && t[j] == ':' && (j + 1 == t.size() || t[j + 1] == ' ' || t[j + 1] == '\n')) out.push_back({i, j});
    i = j;
  }
  return out;
}

template <class T>
const T& pick(const std::vector<T>& v, std::mt19937_64& rng) {
  return v[std::uniform_int_distribution<size_t>(0, v.size() - 1)(rng)];
}

}  // namespace

std::string strip_comments(const std::string& text) {
  std::vector<std::string> v = lines_of(text);
  std::vector<std::string> kept;
  for (auto& l : v) {
    if (!l.empty() && l[0] == '%') {  // a directive (%YAML:1.0) keeps its place
      kept.push_back(l);
      continue;
    }
    const auto h = l.find('#');
    if (h != std::string::npos) l.resize(h);
    while (!l.empty() && (l.back() == ' ' || l.back() == '\r')) l.pop_back();
    if (!l.empty()) kept.push_back(l);
  }
  return join(kept);
}

Mutation mutate(const std::string& text, TextKind kind, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> op_of(0, kind == TextKind::Binary ? 3 : 11);
  const auto num = numbers(text, kind == TextKind::Yaml);
  const auto key = keys(text);
  for (int tries = 0; tries < 20; ++tries) {
    const int op = op_of(rng);
    Mutation m;
    m.text = text;
    if (op == 0) {  // truncated
      const size_t at = std::uniform_int_distribution<size_t>(0, text.size())(rng);
      m.text.resize(at);
      m.what = "truncated at byte " + std::to_string(at);
      m.must_refuse = kind == TextKind::Binary && at < text.size();  // an image cut short: its decoder's warning is an error
      return m;
    }
    if (op == 1) {  // bytes overwritten
      const int n = std::uniform_int_distribution<int>(1, 8)(rng);
      for (int k = 0; k < n && !m.text.empty(); ++k)
        m.text[std::uniform_int_distribution<size_t>(0, m.text.size() - 1)(rng)] = static_cast<char>(rng() & 0xFF);
      m.what = std::to_string(n) + " bytes overwritten";
      m.must_refuse = kind == TextKind::Binary && m.text != text;  // a PNG's CRCs, a JPEG's entropy code
      return m;
    }
    if (op == 2) {  // binary junk or nothing
      const size_t n = std::uniform_int_distribution<size_t>(0, 600)(rng);
      m.text.assign(n, '\0');
      for (auto& c : m.text) c = static_cast<char>(rng() & 0xFF);
      if (kind == TextKind::Table && n > 0) m.text[0] = '\0';  // so a table is binary, not by chance a number
      m.what = n == 0 ? "emptied" : "replaced by " + std::to_string(n) + " random bytes";
      m.must_refuse = true;
      return m;
    }
    if (op == 3) {  // a block of the file repeated (binary: a chunk duplicated)
      const size_t a = std::uniform_int_distribution<size_t>(0, text.size())(rng);
      const size_t n = std::uniform_int_distribution<size_t>(0, std::min<size_t>(200, text.size() - a))(rng);
      m.text.insert(a, text.substr(a, n));
      m.what = "bytes " + std::to_string(a) + "+" + std::to_string(n) + " repeated";
      // Bytes repeated at the very end are trailing data after a whole file (after PNG's IEND): readable.
      m.must_refuse = kind == TextKind::Binary && n > 0 && a + n < text.size();
      return m;
    }
    if ((op >= 4 && op <= 6) && !num.empty()) {
      const Span s = pick(num, rng);
      static const std::vector<std::string> nonfinite{".nan", ".inf", "-.inf", ".NaN", "nan", "inf", "1e999"};
      static const std::vector<std::string> extreme{"1e308", "-1e308", "-1", "0", "-0.001", "4294967297", "99999999999999999999", "1e-320", "0.5"};
      static const std::vector<std::string> retyped{"abc", "[1, 2]", "{a: 1}", "true", "''", "~", "1.5.2", "12abc"};
      std::string by;
      if (op == 4) {
        by = pick(nonfinite, rng);
        m.must_refuse = true;
      } else if (op == 5) {
        by = pick(extreme, rng);
      } else {
        by = pick(retyped, rng);
        m.must_refuse = kind == TextKind::Table && by != "true" && by != "''";  // a row of numbers holds no word
        if (kind == TextKind::Table && (by == "[1, 2]" || by == "{a: 1}" || by == "~")) m.must_refuse = true;
      }
      m.what = "number '" + text.substr(s.begin, s.end - s.begin) + "' at byte " + std::to_string(s.begin) + " -> " + by;
      m.text.replace(s.begin, s.end - s.begin, by);
      return m;
    }
    std::vector<std::string> ls = lines_of(text);
    if (ls.empty()) continue;
    const size_t li = std::uniform_int_distribution<size_t>(0, ls.size() - 1)(rng);
    if (op == 7) {  // a line deleted
      m.what = "line " + std::to_string(li + 1) + " deleted";
      ls.erase(ls.begin() + li);
      m.text = join(ls);
      return m;
    }
    if (op == 8 && kind == TextKind::Yaml) {  // a "key: value" line duplicated: a duplicated key
      const std::string& l = ls[li];
      size_t b = 0;
      while (b < l.size() && l[b] == ' ') ++b;
      const auto colon = l.find(": ");
      const bool key_line = b < l.size() && l[b] != '-' && l[b] != '%' && colon != std::string::npos &&
                            (std::isalpha(static_cast<unsigned char>(l[b])) || l[b] == '_') && l.find_first_of("{[") > colon;
      if (!key_line || l.find('{') != std::string::npos) continue;
      if (colon + 2 >= l.size()) continue;  // a map's header: its duplicate would hold nothing
      m.what = "line " + std::to_string(li + 1) + " duplicated: " + l.substr(b, 40);
      ls.insert(ls.begin() + li, l);
      m.text = join(ls);
      m.must_refuse = true;
      return m;
    }
    if (op == 8 && kind == TextKind::Table) {  // a field added to a row
      m.what = "line " + std::to_string(li + 1) + " given an extra field";
      ls[li] += " 1";
      m.text = join(ls);
      m.must_refuse = std::string("0123456789-+.").find(ls[li].empty() ? 'x' : ls[li][0]) != std::string::npos;  // a sphere row, not an OBJ record
      return m;
    }
    if (op == 9 && !key.empty()) {  // a key misspelt
      const Span s = pick(key, rng);
      const std::string was = text.substr(s.begin, s.end - s.begin);
      std::string now = was;
      now[std::uniform_int_distribution<size_t>(0, now.size() - 1)(rng)] = static_cast<char>('a' + rng() % 26);
      if (now == was) now += "x";
      m.what = "key '" + was + "' -> '" + now + "'";
      m.text.replace(s.begin, s.end - s.begin, now);
      return m;
    }
    if (op == 10 && !key.empty()) {  // a flow-map entry duplicated: {a: 1, b: 2} -> {a: 1, a: 1, b: 2}
      const Span s = pick(key, rng);
      const size_t open = text.rfind('{', s.begin), nl = text.rfind('\n', s.begin);
      if (open == std::string::npos || (nl != std::string::npos && nl > open)) continue;
      const size_t end = text.find_first_of(",}", s.end);
      if (end == std::string::npos || text.find_first_of("[{", s.end) < end) continue;
      const std::string entry = text.substr(s.begin, end - s.begin);
      m.text.insert(s.begin, entry + ", ");
      m.what = "flow entry duplicated: " + entry.substr(0, 40);
      m.must_refuse = true;
      return m;
    }
    if (op == 11 && !key.empty()) {  // a value replaced by a list, a map or nothing
      const Span s = pick(key, rng);
      const size_t v0 = s.end + 1;
      const size_t v1 = text.find_first_of(kind == TextKind::Yaml ? ",}\n" : "\n", v0);
      if (v1 == std::string::npos || v1 <= v0 + 1) continue;
      static const std::vector<std::string> values{" [1, 2, 3]", " {x: 1}", " \"\"", " []", " -1", " [.nan, 1, 2]"};
      const std::string by = pick(values, rng);
      m.what = "value of '" + text.substr(s.begin, s.end - s.begin) + "' -> " + by;
      m.must_refuse = by == " [.nan, 1, 2]";
      m.text.replace(v0, v1 - v0, by);
      return m;
    }
  }
  Mutation m{text.substr(0, text.size() / 2), "truncated at half", false};
  return m;
}

}  // namespace crushlab::fuzz

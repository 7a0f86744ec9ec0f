// snprintf / vsnprintf for the MCU image: newlib-nano's versions reach malloc (and need an
// extra link flag for %f). This one formats into the caller's buffer only, never allocates,
// and covers what the firmware's messages use: %d %i %u %x %X %c %s %p %f %g %e %% with
// flags '-' '0' '+' ' ', width, precision (also '*') and the h/l/ll/z/j length modifiers.
// Floating point is formatted in single precision (the MCU's FPU), %g and %e as %f.
#include <cstdarg>
#include <cstddef>
#include <cstdint>

namespace {

struct Out {
  char* buf;
  size_t cap;
  size_t len = 0;
  void put(char c) {
    if (len + 1 < cap) buf[len] = c;
    ++len;
  }
  void pad(char c, int n) {
    for (; n > 0; --n) put(c);
  }
};

struct Spec {
  bool left = false, zero = false, plus = false, space = false;
  int width = 0, precision = -1;
};

void emit(Out& o, const Spec& s, const char* sign, const char* digits, int ndigits) {
  int slen = 0;
  while (sign[slen]) ++slen;
  const int fill = s.width - slen - ndigits;
  if (!s.left && !s.zero) o.pad(' ', fill);
  for (int i = 0; i < slen; ++i) o.put(sign[i]);
  if (!s.left && s.zero) o.pad('0', fill);
  for (int i = 0; i < ndigits; ++i) o.put(digits[i]);
  if (s.left) o.pad(' ', fill);
}

void emit_uint(Out& o, Spec s, uint64_t v, unsigned base, bool upper, const char* sign) {
  char tmp[24];
  int n = 0;
  const char* dig = upper ? "0123456789ABCDEF" : "0123456789abcdef";
  do {
    tmp[n++] = dig[v % base];
    v /= base;
  } while (v != 0);
  while (n < s.precision && n < int(sizeof tmp)) tmp[n++] = '0';
  char out[24];
  for (int i = 0; i < n; ++i) out[i] = tmp[n - 1 - i];
  if (s.precision >= 0) s.zero = false;
  emit(o, s, sign, out, n);
}

void emit_float(Out& o, Spec s, float v) {
  const char* sign = v < 0.0f ? "-" : (s.plus ? "+" : (s.space ? " " : ""));
  if (v != v) return emit(o, Spec{s.left, false, false, false, s.width, -1}, "", "nan", 3);
  if (v < 0.0f) v = -v;
  if (v > 4.0e9f) return emit(o, Spec{s.left, false, false, false, s.width, -1}, sign, "inf", 3);
  int prec = s.precision < 0 ? 6 : (s.precision > 7 ? 7 : s.precision);
  uint32_t scale = 1;
  for (int i = 0; i < prec; ++i) scale *= 10;
  uint32_t ip = uint32_t(v);
  uint32_t fp = uint32_t((v - float(ip)) * float(scale) + 0.5f);
  if (fp >= scale) {
    fp -= scale;
    ++ip;
  }
  char out[24];
  int n = 0;
  char tmp[12];
  int k = 0;
  do {
    tmp[k++] = char('0' + ip % 10);
    ip /= 10;
  } while (ip != 0);
  while (k > 0) out[n++] = tmp[--k];
  if (prec > 0) {
    out[n++] = '.';
    for (int i = prec - 1; i >= 0; --i) {
      out[n + i] = char('0' + fp % 10);
      fp /= 10;
    }
    n += prec;
  }
  emit(o, s, sign, out, n);
}

int format(char* buf, size_t cap, const char* fmt, va_list ap) {
  Out o{buf, cap};
  for (const char* p = fmt; *p; ++p) {
    if (*p != '%') {
      o.put(*p);
      continue;
    }
    Spec s;
    for (++p;; ++p) {
      if (*p == '-')
        s.left = true;
      else if (*p == '0')
        s.zero = true;
      else if (*p == '+')
        s.plus = true;
      else if (*p == ' ')
        s.space = true;
      else
        break;
    }
    if (*p == '*') {
      s.width = va_arg(ap, int);
      ++p;
    }
    for (; *p >= '0' && *p <= '9'; ++p) s.width = s.width * 10 + (*p - '0');
    if (*p == '.') {
      s.precision = 0;
      if (*++p == '*') {
        s.precision = va_arg(ap, int);
        ++p;
      }
      for (; *p >= '0' && *p <= '9'; ++p) s.precision = s.precision * 10 + (*p - '0');
    }
    int lng = 0;  // 0 int, 1 long, 2 long long, 3 size_t/intmax
    for (;; ++p) {
      if (*p == 'h') continue;
      if (*p == 'l')
        ++lng;
      else if (*p == 'z' || *p == 'j' || *p == 't')
        lng = 3;
      else
        break;
    }
    if (*p == '\0') break;
    switch (*p) {
      case 'd':
      case 'i': {
        int64_t v = lng == 2   ? va_arg(ap, long long)
                    : lng == 1 ? va_arg(ap, long)
                    : lng == 3 ? int64_t(va_arg(ap, ptrdiff_t))
                               : va_arg(ap, int);
        const char* sign = v < 0 ? "-" : (s.plus ? "+" : (s.space ? " " : ""));
        emit_uint(o, s, v < 0 ? uint64_t(-(v + 1)) + 1 : uint64_t(v), 10, false, sign);
        break;
      }
      case 'u':
      case 'x':
      case 'X': {
        uint64_t v = lng == 2   ? va_arg(ap, unsigned long long)
                     : lng == 1 ? va_arg(ap, unsigned long)
                     : lng == 3 ? uint64_t(va_arg(ap, size_t))
                                : va_arg(ap, unsigned);
        emit_uint(o, s, v, *p == 'u' ? 10 : 16, *p == 'X', "");
        break;
      }
      case 'p':
        emit_uint(o, s, uintptr_t(va_arg(ap, void*)), 16, false, "0x");
        break;
      case 'c': {
        const char c = char(va_arg(ap, int));
        emit(o, Spec{s.left, false, false, false, s.width, -1}, "", &c, 1);
        break;
      }
      case 's': {
        const char* str = va_arg(ap, const char*);
        if (str == nullptr) str = "(null)";
        int n = 0;
        while (str[n] && (s.precision < 0 || n < s.precision)) ++n;
        emit(o, Spec{s.left, false, false, false, s.width, -1}, "", str, n);
        break;
      }
      case 'f':
      case 'F':
      case 'g':
      case 'G':
      case 'e':
      case 'E':
        emit_float(o, s, float(va_arg(ap, double)));
        break;
      case '%':
        o.put('%');
        break;
      default:
        o.put('%');
        o.put(*p);
        break;
    }
  }
  if (cap > 0) buf[o.len < cap ? o.len : cap - 1] = '\0';
  return int(o.len);
}

}  // namespace

extern "C" int vsnprintf(char* buf, size_t cap, const char* fmt, va_list ap) {
  return format(buf, cap, fmt, ap);
}

extern "C" int snprintf(char* buf, size_t cap, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  const int n = format(buf, cap, fmt, ap);
  va_end(ap);
  return n;
}

#include "core/hash.h"

#include <openssl/evp.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "core/error.h"

namespace divelab {
namespace {

// OpenSSL's EVP interface (Debian's libssl): a maintained, vectorised SHA-256
// (SHA-NI where the CPU has it) rather than a hand-written one.
struct DigestContext {
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  DigestContext() {
    if (ctx == nullptr || EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr) != 1)
      throw InternalError("OpenSSL could not start a SHA-256 digest");
  }
  ~DigestContext() { EVP_MD_CTX_free(ctx); }
  DigestContext(const DigestContext&) = delete;
  DigestContext& operator=(const DigestContext&) = delete;
  void Update(const void* data, size_t size) {
    if (EVP_DigestUpdate(ctx, data, size) != 1) throw InternalError("SHA-256 update failed");
  }
  std::string Hex() {
    std::array<unsigned char, EVP_MAX_MD_SIZE> md{};
    unsigned int length = 0;
    if (EVP_DigestFinal_ex(ctx, md.data(), &length) != 1)
      throw InternalError("SHA-256 final failed");
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string hex;
    hex.reserve(2 * length);
    for (unsigned int i = 0; i < length; ++i) {
      hex.push_back(kDigits[md[i] >> 4]);
      hex.push_back(kDigits[md[i] & 15]);
    }
    return hex;
  }
};

}  // namespace

std::string Sha256OfFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error(std::filesystem::exists(path, ec) ? "is not a regular file" : "file not found",
                {.file = path.string()});
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw Error(std::string("cannot read: ") + std::strerror(errno), {.file = path.string()});
  DigestContext digest;
  std::array<char, 1 << 16> buffer{};
  while (true) {
    const size_t n = std::fread(buffer.data(), 1, buffer.size(), f.get());
    if (n > 0) digest.Update(buffer.data(), n);
    if (n < buffer.size()) {
      if (std::ferror(f.get()) != 0) throw Error("read error", {.file = path.string()});
      break;
    }
  }
  return digest.Hex();
}

std::string Sha256OfText(std::string_view bytes) {
  DigestContext digest;
  digest.Update(bytes.data(), bytes.size());
  return digest.Hex();
}

}  // namespace divelab

// The master link's cost per datagram (issue 17): sealing and opening one master sample
// (XChaCha20-Poly1305-IETF, 136 bytes of payload, the 24-byte header as associated data),
// against the 1 ms tick. Each end does one seal and one open a tick.
#include <benchmark/benchmark.h>

#include <array>

#include "remedi/hal/master_link.hpp"

namespace {

using namespace remedi::hal;

void BM_MasterLinkSealOpen(benchmark::State& state) {
  LinkKey key;
  key.bytes.fill(42);
  mlink::Keys keys;
  keys.derive(key);
  std::array<std::uint8_t, mlink::kMasterPayload> payload{};
  std::array<std::uint8_t, mlink::kMasterPayload> back{};
  std::array<std::uint8_t, 176> datagram{};
  std::uint64_t seq = 1;
  for (auto _ : state) {
    payload[0] = static_cast<std::uint8_t>(seq);
    const std::size_t n =
        mlink::seal(keys.to_arm, mlink::Header{mlink::Type::kMaster, 0x0123456789ABCDEFull, seq++},
                    payload, datagram);
    const bool ok =
        mlink::open(keys.to_arm, std::span<const std::uint8_t>(datagram.data(), n), back);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(back);
  }
}
BENCHMARK(BM_MasterLinkSealOpen);

void BM_MasterLinkOpenForged(benchmark::State& state) {  // what a flood costs per datagram
  LinkKey key;
  key.bytes.fill(42);
  mlink::Keys keys;
  keys.derive(key);
  std::array<std::uint8_t, mlink::kMasterPayload> payload{}, back{};
  std::array<std::uint8_t, 176> datagram{};
  mlink::seal(keys.to_arm, mlink::Header{mlink::Type::kMaster, 1, 1}, payload, datagram);
  datagram[100] ^= 1;
  for (auto _ : state) {
    const bool ok = mlink::open(keys.to_arm, datagram, back);
    benchmark::DoNotOptimize(ok);
  }
}
BENCHMARK(BM_MasterLinkOpenForged);

}  // namespace

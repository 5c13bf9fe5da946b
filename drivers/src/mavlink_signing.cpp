#include "cella/drivers/mavlink_signing.hpp"

#include "cella/drivers/sha256.hpp"

namespace cella::drivers {

void mavlink_sign(const MavlinkSigningKey& key, const std::uint8_t* frame, std::size_t frame_len,
                  std::uint8_t link_id, std::uint64_t timestamp,
                  std::uint8_t trailer[MavlinkSignature::kTrailerBytes]) {
  trailer[0] = link_id;
  for (std::size_t i = 0; i < 6; ++i) trailer[1 + i] = static_cast<std::uint8_t>(timestamp >> (8 * i));
  Sha256 sha;
  sha.update(key.bytes, sizeof key.bytes);
  sha.update(frame, frame_len);  // header (with magic), payload, CRC
  sha.update(trailer, 7);        // link id and timestamp
  std::uint8_t digest[Sha256::kDigestBytes];
  sha.finish(digest);
  for (std::size_t i = 0; i < 6; ++i) trailer[7 + i] = digest[i];
}

}  // namespace cella::drivers

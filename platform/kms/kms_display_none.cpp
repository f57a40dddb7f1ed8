// KmsDisplay without KMS (BERANN_WITH_KMS=OFF or no EGL): one clear error.
#include "kms/kms_display.hpp"

namespace berann {

Result<std::unique_ptr<KmsDisplay>> KmsDisplay::open(const KmsOptions&) {
  return Error{"--window kms: this build has no KMS support (BERANN_WITH_KMS=OFF)"};
}

}  // namespace berann

#include "platoon/common/version.h"

namespace platoon {

std::string_view Version() { return PLATOON_VERSION; }

}  // namespace platoon

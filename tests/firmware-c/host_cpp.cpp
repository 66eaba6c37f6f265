// The header compiles as C++ and links with extern "C" linkage: a one-call program.
#include "flexfit.h"

#include <cstdio>

int main()
{
    const double pose[6] = {0, 0, 0, 0, 0, 0};
    double setpoints[6] = {1, 1, 1, 1, 1, 1};
    const int32_t status = flexfit_inverse(pose, setpoints);
    std::printf("%s %d\n", flexfit_status_name(status), status);
    return status == FLEXFIT_OK && flexfit_geometry_hash() == FLEXFIT_GEOMETRY_HASH ? 0 : 1;
}

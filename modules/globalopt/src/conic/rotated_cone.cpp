#include "rotated_cone.hpp"

#include <algorithm>
#include <cmath>

namespace cv {
namespace globalopt {
namespace conic {

std::vector<int> rotatedBlockStarts(const Cones& cones) {
    std::vector<int> starts;
    starts.reserve(cones.rsoc.size());
    int o = cones.nonneg;
    for (int d : cones.soc) o += d;
    for (int d : cones.rsoc) {
        starts.push_back(o);
        o += d;
    }
    return starts;
}

void mapRotatedRows(const std::vector<int>& starts, double* v) {
    const double r = std::sqrt(0.5);
    for (int o : starts) {
        const double u = v[o], w = v[o + 1];
        v[o] = r * (u + w);
        v[o + 1] = r * (u - w);
    }
}

void mapRotatedMatrix(const SparseMatrix& G, const std::vector<int>& starts, SparseMatrix& out,
                      std::vector<char>& role) {
    if (starts.empty()) {
        out = G;
        return;
    }
    const double r = std::sqrt(0.5);
    // role[i]: 1 if row i is the u row of a rotated block (its v row is i + 1), 2 if the v row, else 0.
    role.assign(G.rows(), 0);
    for (int o : starts) role[o] = 1, role[o + 1] = 2;
    // Columns of G are sorted by row, so a block's u and v entries are adjacent when both exist.
    // Pass 1 counts, pass 2 fills; a lone u or v entry becomes both rows (zeros kept).
    auto forEach = [&](int j, auto&& emit) {
        const int end = G.outerIndexPtr()[j + 1];
        for (int k = G.outerIndexPtr()[j]; k < end; ++k) {
            const int i = G.innerIndexPtr()[k];
            const double val = G.valuePtr()[k];
            if (role[i] == 0) {
                emit(i, val);
                continue;
            }
            const int o = role[i] == 1 ? i : i - 1;
            double u = 0, v = 0;
            if (role[i] == 1) {
                u = val;
                if (k + 1 < end && G.innerIndexPtr()[k + 1] == i + 1) v = G.valuePtr()[++k];
            } else {
                v = val;
            }
            emit(o, r * (u + v));
            emit(o + 1, r * (u - v));
        }
    };
    // Written straight into the result's compressed arrays (no intermediate copy).
    out.resize(G.rows(), G.cols());
    int* colStart = out.outerIndexPtr();  // zeroed by resize
    for (int j = 0; j < G.cols(); ++j) {
        int c = 0;
        forEach(j, [&](int, double) { ++c; });
        colStart[j + 1] = colStart[j] + c;
    }
    out.resizeNonZeros(colStart[G.cols()]);
    int* rowIndex = out.innerIndexPtr();
    double* values = out.valuePtr();
    for (int j = 0, q = 0; j < G.cols(); ++j)
        forEach(j, [&](int i, double v) {
            rowIndex[q] = i;
            values[q++] = v;
        });
}

}  // namespace conic
}  // namespace globalopt
}  // namespace cv

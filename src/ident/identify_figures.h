// Private: the identify figures, fit.svg/.png (measured and simulated
// velocities, the commands u_r and omega_r over the same stretch, and the
// residuals) and resid.svg/.png (the residual
// correlations with their bounds), as gnuplot scripts and data.
#pragma once

#include <string>
#include <vector>

#include "cleggtune/render/gnuplot.h"
#include "cleggtune/ident/identification.h"
#include "cleggtune/ident/platform_log.h"
#include "cleggtune/ident/residual_analysis.h"

namespace cleggtune::internal {

Figure FitFigure(const std::string& stem, const std::vector<PlatformLog>& logs, const IdentificationResult& r);
Figure ResidualFigure(const std::string& stem, const ResidualAnalysis& a);

}  // namespace cleggtune::internal

// The report page's template (src/train/report/page.html, embedded at build time): HTML, CSS and
// the script that draws the plots, with a mark where the report's data goes.
#pragma once

namespace proprio::report {

const char* pageTemplate();

}  // namespace proprio::report

add_library(divelab_report
  drawing.cc
  html.cc
  illustration.cc
  report.cc
  report_data.cc
  session.cc
  video.cc
)
target_link_libraries(divelab_report PUBLIC divelab_pipeline divelab_advise divelab_capture divelab_core nlohmann_json::nlohmann_json
                      PRIVATE OpenSSL::Crypto fmt::fmt)

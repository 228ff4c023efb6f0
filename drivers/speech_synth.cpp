#include "drivers/speech_synth.h"

#include <espeak-ng/espeak_ng.h>
#include <espeak-ng/speak_lib.h>

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <string>

#include <opencv2/imgproc.hpp>

#include "alerts/pcm_output.h"

namespace stepguard {

namespace {

int collect(short* samples, int count, espeak_EVENT* events) {
  if (samples != nullptr && count > 0 && events != nullptr && events->user_data != nullptr) {
    auto* out = static_cast<std::vector<std::int16_t>*>(events->user_data);
    out->insert(out->end(), samples, samples + count);
  }
  return 0;  // go on
}

}  // namespace

std::vector<std::int16_t> synthesise_phrase(const std::string& text, const std::string& language,
                                            int sample_rate_hz) {
  std::vector<std::int16_t> samples;
  if (text.empty()) {
    return samples;
  }
  // espeak-ng keeps global state: initialised once per process, used under a lock, and
  // never terminated (espeak_Terminate after a synchronous synthesis can hang joining its
  // event thread in Debian 12's 1.51).
  static std::mutex espeak_mutex;
  static int espeak_rate = 0;
  std::lock_guard lock(espeak_mutex);
  if (espeak_rate <= 0) {
    // espeak-ng's own API, not espeak_Initialize, which calls exit() when its data is
    // missing: a device without the voice data must lose speech, not the service.
    espeak_ng_InitializePath(nullptr);
    espeak_ng_ERROR_CONTEXT context = nullptr;
    espeak_ng_STATUS status = espeak_ng_Initialize(&context);
    espeak_ng_ClearErrorContext(&context);
    if (status == ENS_OK) {
      status = espeak_ng_InitializeOutput(ENOUTPUT_MODE_SYNCHRONOUS, 0, nullptr);
    }
    if (status != ENS_OK) {
      char message[256];
      espeak_ng_GetStatusCodeMessage(status, message, sizeof message);
      throw AudioError(std::string("espeak-ng: cannot initialise (is espeak-ng-data "
                                   "installed?): ") +
                       message);
    }
    espeak_rate = espeak_ng_GetSampleRate();
    espeak_SetSynthCallback(&collect);
  }
  if (espeak_SetVoiceByName(language.c_str()) != EE_OK) {
    throw AudioError("espeak-ng: no voice for language '" + language + "'");
  }
  const espeak_ERROR e = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0,
                                      espeakCHARS_UTF8, nullptr, &samples);
  if (e != EE_OK || samples.empty()) {
    throw AudioError("espeak-ng: cannot speak '" + text + "'");
  }
  // Trim leading and trailing silence (below 2 % of the peak).
  int peak = 0;
  for (const std::int16_t s : samples) {
    peak = std::max(peak, std::abs(static_cast<int>(s)));
  }
  const auto loud = [limit = peak / 50](std::int16_t s) {
    return std::abs(static_cast<int>(s)) > limit;
  };
  const auto first = std::find_if(samples.begin(), samples.end(), loud);
  const auto last = std::find_if(samples.rbegin(), samples.rend(), loud).base();
  std::vector<std::int16_t> trimmed(first, std::max(first, last));
  if (espeak_rate == sample_rate_hz || trimmed.empty()) {
    return trimmed;
  }
  const cv::Mat in(1, static_cast<int>(trimmed.size()), CV_16SC1, trimmed.data());
  cv::Mat out;
  const auto resampled =
      static_cast<int>(static_cast<double>(trimmed.size()) * sample_rate_hz / espeak_rate);
  cv::resize(in, out, cv::Size(std::max(1, resampled), 1), 0, 0, cv::INTER_LINEAR);
  return {out.ptr<std::int16_t>(), out.ptr<std::int16_t>() + out.cols};
}

}  // namespace stepguard

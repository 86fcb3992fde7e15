// dgsim GNSS: receiver output encoders - UBX payloads of the u-blox 6 (RXM-RAW, RXM-SFRB) and
// u-blox M8 (RXM-RAWX, RXM-SFRBX) raw messages, NAV-PVT, TIM-TP and TIM-TM2 - and the RINEX 3.04
// observation writer of the base station. Frames are built with dgkit::ubx::EncodeFrame.
#pragma once

#include "dgsim/gnss/lnav.hpp"
#include "dgsim/gnss/receiver.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace dgsim::gnss {

// UBX class/id pairs used here.
inline constexpr uint8_t kUbxClsRxm = 0x02, kUbxIdRxmRaw = 0x10, kUbxIdRxmSfrb = 0x11,
                         kUbxIdRxmRawx = 0x15, kUbxIdRxmSfrbx = 0x13;
inline constexpr uint8_t kUbxClsNav = 0x01, kUbxIdNavPvt = 0x07;
inline constexpr uint8_t kUbxClsTim = 0x0D, kUbxIdTimTp = 0x01, kUbxIdTimTm2 = 0x03;

// RXM-RAW (u-blox 6): iTOW = the epoch's receiver time tag in ms; mesQI 7; lli bit 0 = loss of
// lock since the previous epoch.
std::vector<uint8_t> RxmRawPayload(const SimEpoch& ep);
// RXM-SFRB (u-blox 6): 10 words of 24 data bits (parity stripped, upright), top byte = sign
// extension of bit 23 as in real u-blox 6 data.
std::vector<uint8_t> RxmSfrbPayload(int channel, int prn, const LnavSubframe& sf);
// RXM-RAWX (u-blox M8, version 1): rcvTow = tag, locktime in ms (0 after a slip), trkStat
// pr/cp/half-cycle valid, standard deviations from the noise model.
std::vector<uint8_t> RxmRawxPayload(const SimEpoch& ep, int leap_s,
                                    const ReceiverNoiseConfig& noise);
// RXM-SFRBX (u-blox M8, version 2): each dwrd = 24 upright data bits << 6 | D25..D30.
std::vector<uint8_t> RxmSfrbxPayload(int channel, int prn, const LnavSubframe& sf);

struct PvtSolution {
  GpsTime t;  // GPS time of the solution
  Eigen::Vector3d r_e_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_e_mps = Eigen::Vector3d::Zero();
  double h_acc_m = 1, v_acc_m = 1.5, s_acc_mps = 0.1, t_acc_s = 2e-8;
  int num_sv = 0;
  double pdop = 0;
};
std::vector<uint8_t> NavPvtPayload(const PvtSolution& pvt);
// TIM-TP: the pulse at GPS time `pulse` (whole second), quantization error in seconds.
std::vector<uint8_t> TimTpPayload(GpsTime pulse, double q_err_s);
struct TimeMark {
  int count = 0;
  GpsTime rising, falling;  // measured edge times (GPS)
  bool new_rising = false, new_falling = false;
  double acc_est_s = 2e-8;
};
std::vector<uint8_t> TimTm2Payload(const TimeMark& tm);

// RINEX 3.04 GPS observation file with C1C L1C D1C S1C.
struct RinexObsHeaderInfo {
  std::string marker_name = "BASE";
  std::string receiver_type = "DGSIM-GEODETIC";
  std::string antenna_type = "DGSIM-CHOKE";
  Eigen::Vector3d approx_r_e_m = Eigen::Vector3d::Zero();
  double interval_s = 1.0;
  GpsTime first_obs;
  std::string program = "dgsim";
  std::string run_date = "";  // fixed text, so that outputs are reproducible
};
std::string FormatRinex3ObsHeader(const RinexObsHeaderInfo& info);
std::string FormatRinex3ObsEpoch(const SimEpoch& ep);

}  // namespace dgsim::gnss

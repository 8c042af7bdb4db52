// What the page knows: the last answers of the API, and what the operator has chosen.

export const view = {
  map: null, rooms: [], path: [], trail: [], state: null, version: -1, mode: "semantic",
  selected: null, basicGoal: null, weights: {}, via: [], study: null, beacons: null,
  settingPose: false, poseStart: null, poseJustSet: false, elements: [], deviations: [], survey: null, splitSurvey: null, changes: [],
  fleet: [], robot: null,
};

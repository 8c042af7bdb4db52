"""What the GUI benchmarks run in the page (Playwright's ``page.evaluate``)."""

# the 2-D map drawn each animation frame for `seconds`: frames per second
MAP_FPS = """async (seconds) => {
  let frames = 0;
  const start = performance.now();
  await new Promise((done) => {
    const step = (now) => {
      bimnav.draw();
      frames += 1;
      if (now - start < seconds * 1000) requestAnimationFrame(step); else done();
    };
    requestAnimationFrame(step);
  });
  return frames / ((performance.now() - start) / 1000);
}"""

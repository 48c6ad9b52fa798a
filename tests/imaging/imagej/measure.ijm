names = newArray("disk", "square", "ellipse", "lshape", "diagonal", "rows", "pour");
run("Set Measurements...", "area perimeter fit shape feret's redirect=None decimal=9");
for (i = 0; i < names.length; i++) {
  open("DIR/" + names[i] + (i < 5 ? ".pgm" : ".png"));
  setThreshold(128, 255);
  run("Analyze Particles...", "display clear");
  saveAs("Results", "DIR/" + names[i] + ".csv");
  close();
}
eval("script", "System.exit(0);");

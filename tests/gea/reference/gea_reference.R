# Reference for tests/gea/test_association.py: eq. 1 means and Table-1-style Pearson correlation.
# Run from tests/gea/reference with Rscript gea_reference.R (R 4.2.2); it writes ratings_r.csv
# and prints the means and the correlation matrix copied into the test.
set.seed(11)
g <- sprintf("g%02d", 1:8); r <- sprintf("r%02d", 1:5); e <- c("happy","angry","sad","neutral")
d <- expand.grid(gait_id=g, rater=r, emotion=e, stringsAsFactors=FALSE)
d$rating <- sample(1:5, nrow(d), replace=TRUE)
write.csv(d, "ratings_r.csv", row.names=FALSE)
m <- aggregate(rating ~ gait_id + emotion, d, mean)
w <- reshape(m, idvar="gait_id", timevar="emotion", direction="wide")
w <- w[, c("gait_id", paste0("rating.", e))]
print(w, digits=10)
print(cor(w[, -1]), digits=10)
